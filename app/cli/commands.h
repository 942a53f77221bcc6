#pragma once
/// The CLI verbs. Each returns the process exit code; errors are thrown as
/// specula::Error and turned into a message and exit code 1 by main.
namespace specula::cli {

int renderCommand(int argc, char** argv);
int infoCommand(int argc, char** argv);
int inspectCommand(int argc, char** argv);
int presetCommand(int argc, char** argv);
int sweepCommand(int argc, char** argv);
int benchCommand(int argc, char** argv);
int mergeCommand(int argc, char** argv);
int exportPovCommand(int argc, char** argv);
int compareGlCommand(int argc, char** argv);

}  // namespace specula::cli
