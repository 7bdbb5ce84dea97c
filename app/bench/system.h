// system.h — what the bench asks the operating system: machine, threads, load, clock, the plotting tool.
#pragma once
#include <string>
#include <vector>

namespace diffenv {

std::string hostName();
std::string cpuModel();     // /proc/cpuinfo "model name" (or "unknown CPU")
int benchThreads();         // LP_NUM_THREADS if set (lavapipe's rasteriser threads), else hardware threads
std::string loadAverage();  // "1.23 0.98 0.50" from /proc/loadavg, or "n/a"
std::string isoTimeUtc();   // 2024-01-31T12:34:56Z

// The interpreter for app/bench/plot.py: /usr/bin/python3 if it exists (Debian's, with python3-matplotlib),
// else python3 from PATH.
std::string findPython();
// app/bench/plot.py beside the executable, in ../share/diffenv, or in the source tree's app/; empty if none.
std::string findPlotScript();
// Runs argv[0] (PATH lookup) with argv, waits; returns its exit status (127: could not start; 128+n: signal n).
// `quiet`: its stdout and stderr go to /dev/null.
int runProcess(const std::vector<std::string>& argv, bool quiet = false);

}  // namespace diffenv
