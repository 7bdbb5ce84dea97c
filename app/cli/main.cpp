// main.cpp — entry point: hands the command line to the CLI.
#include "app/cli/cli.h"

int main(int argc, char** argv) { return diffenv::runCli(argc, argv); }
