// reflex: runs scenario files (see `reflex --help` and scenarios/README.md).

#include "scenarios/command.h"

int main(int argc, char** argv) { return reflex::scenarios::Main(argc, argv, "reflex", {}); }
