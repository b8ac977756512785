// vicinity: the command-line entry point. Dispatches to a subcommand and is the one boundary
// where user errors become a single "vicinity: ..." line and an exit code (1 bad input, 2 usage).
#include <cstdio>
#include <cstring>
#include <exception>
#include <string_view>

#include "app/Args.h"
#include "app/Commands.h"
#include "base/InputError.h"

namespace {

constexpr const char* kUsage =
    "usage: vicinity COMMAND [options]\n"
    "commands:\n"
    "  gen KIND -n N -o FILE   write a synthetic scene (cylinder, fireball, random, sphere, pair, overlap)\n"
    "  info FILE               describe a particle file (csv, ply, lammps dump, xyz)\n"
    "  render FILE -o IMAGE    ray trace one frame to .png or .exr (with depth)\n"
    "  bake FILE -o TEX.exr    bake vicinity shading (per-particle ambient occlusion) to OpenEXR\n"
    "  serve --scene FILE      the render server: WebSocket frames to a browser, static client, /metrics\n"
    "run 'vicinity COMMAND --help' for a command's options\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string_view command = argv[1];
  try {
    if (command == "gen") return vicinity::run_gen(argc, argv);
    if (command == "info") return vicinity::run_info(argc, argv);
    if (command == "render") return vicinity::run_render(argc, argv);
    if (command == "bake") return vicinity::run_bake(argc, argv);
    if (command == "serve") return vicinity::run_serve(argc, argv);
    std::fprintf(stderr, "vicinity: unknown command '%s'\n%s", argv[1], kUsage);
    return 2;
  } catch (const vicinity::HelpRequest& help) {
    std::fputs(help.text.c_str(), stdout);
    return 0;
  } catch (const vicinity::InputError& e) {
    std::fprintf(stderr, "vicinity %s: %s\n", argv[1], e.what());
    return 1;
  } catch (const vicinity::UsageError& e) {
    std::fprintf(stderr, "vicinity %s: %s\n", argv[1], e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "vicinity %s: out of memory\n", argv[1]);
    return 1;
  } catch (const std::exception& e) {  // library failures (Embree, OpenEXR) that are not the input's fault
    std::fprintf(stderr, "vicinity %s: internal error: %s\n", argv[1], e.what());
    return 1;
  }
}
