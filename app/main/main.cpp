// main.cpp — entry point: hands the command line to the dispatch.
#include "app/main/dispatch.h"

int main(int argc, char** argv) { return diffenv::runCli(argc, argv); }
