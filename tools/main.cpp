// `giv`: encode meshes to GIV, decode, inspect, verify, and make the built-in synthetic video.
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "cli.hpp"
#include "commands.hpp"

namespace {

const char kHelp[] =
    "giv - Geometry-Image Video: 3D video (closed triangle meshes whose connectivity changes "
    "every\n"
    "frame) coded as geometry images in H.264.\n"
    "\n"
    "Usage: giv <command> [options]   (giv <command> --help for its options)\n"
    "\n"
    "Commands:\n"
    "  encode   -o OUT.giv [options] INPUT...   encode mesh frames (files, a directory or a glob)\n"
    "  decode   IN.giv -o DIR [options]         write the frames of one tier as PLY or OBJ files\n"
    "  info     IN.giv [--json]                 sequence, tiers, segments, layouts, keyframes\n"
    "  verify   IN.giv                          check CRCs, decode every tier, check "
    "watertightness\n"
    "  synth    -o DIR [options]                write the built-in synthetic 3D video\n"
    "  compare  A B [--json]                    distance between two meshes or two frame folders\n"
    "  serve    DIR [--port N]                  HTTP server (range requests) for the web player\n"
    "\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace giv::cli;
  if (argc < 2) {
    std::fputs(kHelp, stderr);
    std::fputs(kExitHelp, stderr);
    return kExitUsage;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::fputs(kHelp, stdout);
    std::fputs(kExitHelp, stdout);
    return kExitOk;
  }
  if (cmd == "--version") {
    std::puts("giv 1.0.0 (GIV bitstream 1.0)");
    return kExitOk;
  }
  int (*run)(int, char**) = nullptr;
  if (cmd == "encode")
    run = cmd_encode;
  else if (cmd == "decode")
    run = cmd_decode;
  else if (cmd == "info")
    run = cmd_info;
  else if (cmd == "verify")
    run = cmd_verify;
  else if (cmd == "synth")
    run = cmd_synth;
  else if (cmd == "compare")
    run = cmd_compare;
  else if (cmd == "serve")
    run = cmd_serve;
  if (!run) {
    std::fprintf(stderr, "giv: unknown command '%s' (see 'giv --help')\n", cmd.c_str());
    return kExitUsage;
  }
  try {
    return run(argc - 2, argv + 2);
  } catch (const HelpShown&) {
    return kExitOk;
  } catch (const Failure& f) {
    std::fflush(stdout);
    std::fprintf(stderr, "giv %s: %s\n", cmd.c_str(), f.message.c_str());
    return f.exit_code;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "giv %s: out of memory\n", cmd.c_str());
    return kExitInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "giv %s: internal error: %s\n", cmd.c_str(), e.what());
    return kExitInternal;
  }
}
