// cli.h — the diffenv command line (render, reference, compare, devices, bench, viewer).
#pragma once

namespace diffenv {
int runCli(int argc, char** argv);
}
