// The `quadplan` command line. Exit status: 0 success, 2 bad input (one message naming the
// file, line and field), 1 anything else.
#pragma once

#include <CLI/CLI.hpp>

namespace quadplan {

int main_command(int argc, char** argv);

}  // namespace quadplan
