// dispatch.h — the diffenv command line: every command's flags, and the one command they name (above all the others).
#pragma once

namespace diffenv {
int runCli(int argc, char** argv);
}
