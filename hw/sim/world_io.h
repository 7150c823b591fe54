#pragma once
/// Where worlds come from: the YAML world format (docs/worlds.md), seeded
/// generators, real floor plans (ROS map_server maps, bare images) and Gazebo
/// SDF box worlds. Every loader rejects bad input with InputError naming the
/// file, line or key.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hw/sim/sim_options.h"
#include "hw/sim/world.h"

namespace trolleybot {
class YamlNode;
}

namespace trolleybot::hw::sim {

/// Loads a world from a spec:
///  - `gen:office?seed=3&trolleys=4`, `gen:terminal?seed=3&trolleys=8`
///  - a YAML world file (`*.yaml` with a `walls`/`obstacles` document)
///  - a ROS map_server map (`*.yaml` with an `image:` key) or an image
///    (`*.png`, `*.pgm`, with `?resolution=0.05`)
///  - a Gazebo SDF world (`*.sdf`, `*.world`)
/// Imports take `?ceiling=H&trolleys=N&seed=K&furniture_height=H`.
World loadWorld(const std::string& spec);

World loadWorldYaml(const std::string& path);
World parseWorldYamlNode(const YamlNode& root);
World parseWorldYaml(const std::string& text, const std::string& source);
/// Writes the YAML world format (round-trips through loadWorldYaml).
void saveWorldYaml(const World& world, const std::string& path);

struct GeneratorOptions {
  uint64_t seed = 1;
  int trolleys = 4;
};
/// 20 m x 20 m: rooms off a corridor, doors, furniture, pillars, a lowered corridor ceiling.
World generateOffice(const GeneratorOptions& options);
/// 40 m x 100 m: two halls, a corridor, side rooms, check-in islands, pillars, two ceiling heights.
World generateTerminal(const GeneratorOptions& options);

struct ImportOptions {
  double resolution = 0.05;        ///< [m/px] for a bare image
  double ceiling = 3.0;            ///< [m] walls are extruded to it
  double furniture_height = 0.75;  ///< [m] grey pixels of a furniture map become obstacles this high
  int trolleys = 0;                ///< placed in reachable free space after import
  uint64_t seed = 1;
  /// The robot's start; when not given, the free cell with the most room in
  /// the largest region inside the building (the dock goes beside it).
  std::optional<Pose2> start;
};
/// A ROS map_server YAML (image, resolution, origin, negate, occupied_thresh, free_thresh).
World importRosMap(const std::string& yaml_path, const ImportOptions& options);
/// A bare PNG/PGM: white (> 250) is free floor, everything else wall. For
/// NAME_furnitures.png beside NAME.png, what is free in NAME.png but not in
/// the furnished plan becomes obstacles `furniture_height` high.
World importImage(const std::string& image_path, const ImportOptions& options);
/// Gazebo SDF: every <box> collision with its composed pose becomes a box;
/// other geometry is skipped and counted in one warning on stderr.
World importSdf(const std::string& sdf_path, const ImportOptions& options, int* skipped = nullptr);

/// Chooses a start pose (the free cell with the most clearance in the largest
/// free region) and puts the dock beside it; used by imports.
void placeStartAndDock(World& world, const BaseOptions& base);
/// Places n trolleys in free space that the base can reach from world.start,
/// each with a clear approach lane behind its handle that the car-like body
/// can drive into, and from whose grasp pose it can drive back to the dock
/// holding the trolley (CarReachability); in turn anywhere, behind furniture,
/// and inside one of `rooms` (when given). Throws InputError when the world
/// has no room for them.
void placeTrolleys(World& world, int n, uint64_t seed, const BaseOptions& base,
                   const std::vector<Polygon2>& rooms = {});

/// What the robot can fetch in a world, on its ground truth (the same test
/// placeTrolleys keeps generated trolleys to): whether the base reaches from
/// the start a pose that puts the load on the dock, and for each trolley
/// whether the base reaches its approach lane and can drive from its grasp
/// pose back to the dock holding it.
struct Fetchability {
  bool dock = false;
  std::vector<bool> trolleys;
};
Fetchability fetchability(const World& world, const BaseOptions& base);
/// The same test for trolleys standing at `poses` in `world` (someone moved
/// them there): whether the base could fetch each from there.
std::vector<bool> fetchableAt(const World& world, const BaseOptions& base, const std::vector<Pose2>& poses);

/// Every coordinate of a world lies within this of its origin [m]: larger
/// worlds (or a wall to 1e12 m) are rejected where they are loaded.
constexpr double kMaxWorldExtent = 2000.0;

/// Something wrong with a world: the element ("start", "dock", "trolleys[2]",
/// "solids[5]") and what.
struct WorldProblem {
  std::string element, what;
};
/// Everything that keeps a world from being simulated: coordinates beyond
/// kMaxWorldExtent or not finite, solids that start at or above the ceiling,
/// a start, dock or trolley outside the building or inside a solid.
std::vector<WorldProblem> worldProblems(const World& world);
/// Throws InputError(where, the first problem) when there is one.
void validateWorld(const World& world, const std::string& where);
/// Why the robot cannot stand at `pose` ("" when it can): outside the
/// building, or its footprint overlapping a solid lower than its body.
std::string poseProblem(const World& world, const Pose2& pose, const BaseOptions& base);

/// Why a trolley at `pose` cannot stand there ("" when it can): overlap with a
/// solid or another trolley, or outside the world.
std::string trolleyPlacementProblem(const World& world, const Pose2& pose, int ignore_index = -1);

}  // namespace trolleybot::hw::sim
