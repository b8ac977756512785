// The `vicinity` subcommands. Each returns the process exit code; InputError and UsageError
// propagate to main(), the one place they become an error line.
#pragma once

namespace vicinity {

int run_gen(int argc, char** argv);
int run_info(int argc, char** argv);
int run_render(int argc, char** argv);
int run_bake(int argc, char** argv);
int run_serve(int argc, char** argv);

}  // namespace vicinity
