#include "tools/cli/commands.hpp"

int main(int argc, char** argv) {
  return quadplan::main_command(argc, argv);
}
