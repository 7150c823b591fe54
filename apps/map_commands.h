#pragma once
/// `trolleybot map WORLD --sweep -o DIR` (the hybrid mapper along the
/// simulator's oracle sweep, with pictures of every layer and the saved map)
/// and `trolleybot eval layout WORLD --sweep` (the layout scored against the
/// world's ground-truth rooms).

#include <string>
#include <vector>

#include "apps/cli_args.h"

namespace trolleybot::apps {

int runMapCommand(const std::vector<std::string>& args);
int evalLayout(const CliArgs& a);
/// The options of `eval layout` (for the eval command group).
std::vector<OptionDoc> layoutOptions();
/// `trolleybot eval objects WORLD --sweep`: proposals and the obstacle layer against the ground truth.
int evalObjects(const CliArgs& a);
std::vector<OptionDoc> objectOptions();

}  // namespace trolleybot::apps
