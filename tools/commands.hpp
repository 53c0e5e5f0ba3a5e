// Entry points of the `giv` subcommands: argv holds the arguments after the command name.
#ifndef GIV_TOOLS_COMMANDS_HPP
#define GIV_TOOLS_COMMANDS_HPP

namespace giv::cli {

int cmd_encode(int argc, char** argv);
int cmd_decode(int argc, char** argv);
int cmd_info(int argc, char** argv);
int cmd_verify(int argc, char** argv);
int cmd_synth(int argc, char** argv);
int cmd_compare(int argc, char** argv);
int cmd_serve(int argc, char** argv);

}  // namespace giv::cli

#endif  // GIV_TOOLS_COMMANDS_HPP
