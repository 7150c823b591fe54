#pragma once
/// Reader of TSPLIB SOP files (TYPE: SOP, EDGE_WEIGHT_FORMAT: FULL_MATRIX):
/// node 1 is the start and node n the end; an entry -1 in row j, column i
/// means node i precedes node j; the dimension is repeated as the first
/// number of EDGE_WEIGHT_SECTION.

#include <string>

#include "skills/sop_problem.h"

namespace trolleybot::skills {

/// Throws InputError naming the file and line of anything malformed.
SopProblem readTsplibSop(const std::string& path);
SopProblem parseTsplibSop(const std::string& text, const std::string& source);

}  // namespace trolleybot::skills
