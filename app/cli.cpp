// cli.cpp — placeholder until the commands land.
#include "app/cli.h"

namespace diffenv {
int runCli(int, char**) { return 0; }
}
