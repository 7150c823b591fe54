// Saving and loading the hybrid map (`trolleybot map`, `run`'s map/):
// hybrid_map.txt (the map's text part) and layers.bin (its grids).

#include "world_model/hybrid_mapper_internal.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/errors.h"

namespace trolleybot::world_model {

using namespace mapper_internal;

namespace {

std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

template <typename T>
void writeBlob(std::ofstream& os, const std::vector<T>& v) {
  const uint64_t n = v.size();
  os.write(reinterpret_cast<const char*>(&n), sizeof n);
  os.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

template <typename T>
bool readBlob(std::ifstream& is, std::vector<T>* v, uint64_t expected) {
  uint64_t n = 0;
  if (!is.read(reinterpret_cast<char*>(&n), sizeof n) || n != expected) return false;
  v->resize(n);
  return static_cast<bool>(is.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(n * sizeof(T))));
}

void writePolygon(std::ostream& os, const Polygon2& p) {
  os << p.size();
  for (const Vec2& v : p) os << ' ' << hex(v.x()) << ' ' << hex(v.y());
}

}  // namespace

void HybridMapper::save(const std::string& dir) {
  finishLayout();  // the memory back from the worker, its layout applied
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const Impl& m = *impl_;
  const OccupancyLayers::State s = m.layers.state();
  {
    std::ofstream os(fs::path(dir) / "layers.bin", std::ios::binary);
    if (!os) throw InputError(dir + "/layers.bin", "cannot write");
    writeBlob(os, s.band);
    writeBlob(os, s.walls);
    writeBlob(os, s.seen);
    writeBlob(os, s.near);
    writeBlob(os, m.mem.labels);
    writeBlob(os, s.top);  // version 2
  }
  std::ofstream os(fs::path(dir) / "hybrid_map.txt");
  if (!os) throw InputError(dir + "/hybrid_map.txt", "cannot write");
  os << "trolleybot-hybrid-map 2\n";
  os << "grid " << hex(s.origin.x()) << ' ' << hex(s.origin.y()) << ' ' << s.width << ' ' << s.height << ' ' << s.scans
     << '\n';
  os << "labels " << hex(m.mem.label_origin.x()) << ' ' << hex(m.mem.label_origin.y()) << ' ' << m.mem.label_width
     << ' ' << m.mem.label_height << '\n';
  os << "counters " << map_.scans << ' ' << map_.layout_updates << ' ' << hex(map_.stamp) << ' ' << m.mem.next_room_id
     << ' ' << m.since_layout << ' ' << warnings_ << ' ' << m.tracker.nextId() << ' ' << hex(m.last_base.x()) << ' '
     << hex(m.last_base.y()) << '\n';
  os << "frozen " << m.mem.frozen.size();
  for (int id : m.mem.frozen) os << ' ' << id;
  os << '\n';
  os << "previous " << m.mem.previous_cells.size();
  for (const auto& [id, cells] : m.mem.previous_cells) os << ' ' << id << ' ' << cells;
  os << '\n';
  for (const MapRoom& r : map_.rooms) {
    os << "room " << r.id << ' ' << r.corridor << ' ' << r.neighbours << ' ' << r.cells << ' ' << hex(r.centroid.x())
       << ' ' << hex(r.centroid.y()) << ' ' << r.complete << ' ';
    writePolygon(os, r.polygon);
    os << '\n';
  }
  for (const WallSegment& w : m.mem.wall_layout.segments())
    os << "wall " << w.id << ' ' << hex(w.a.x()) << ' ' << hex(w.a.y()) << ' ' << hex(w.b.x()) << ' ' << hex(w.b.y())
       << '\n';
  for (const TrackedProposal& t : m.tracker.tracks()) {
    const ShapeFeatures& f = t.last;
    os << "proposal " << t.id << ' ' << static_cast<int>(t.state) << ' ' << hex(t.centroid.x()) << ' '
       << hex(t.centroid.y()) << ' ' << t.sightings << ' ' << hex(t.first_seen) << ' ' << hex(t.last_seen) << ' '
       << f.points << ' ' << hex(f.area) << ' ' << hex(f.volume) << ' ' << hex(f.i1) << ' ' << hex(f.i2) << ' '
       << hex(f.centroid.x()) << ' ' << hex(f.centroid.y()) << ' ' << hex(f.centroid.z()) << ' ';
    writePolygon(os, f.footprint);
    os << '\n';
  }
  for (const Frontier& f : map_.frontiers) {
    os << "frontier " << f.room << ' ' << hex(f.target.x()) << ' ' << hex(f.target.y()) << ' ';
    writePolygon(os, f.cells);  // the cells as a point list
    os << '\n';
  }
  for (const Polygon2& p : map_.obstacles) {
    os << "obstacle ";
    writePolygon(os, p);
    os << '\n';
  }
  os << "obstacle_layer " << m.obstacle_layer.nextId() << ' ' << m.since_prune << '\n';
  for (const MapObstacle& o : m.obstacle_layer.obstacles()) {
    os << "map_obstacle " << o.id << ' ' << o.sightings << ' ' << hex(o.first_seen) << ' ' << hex(o.last_seen) << ' ';
    writePolygon(os, o.polygon);
    os << '\n';
  }
  os << "end\n";
  if (!os) throw InputError(dir + "/hybrid_map.txt", "write failed");
}

HybridMapper HybridMapper::load(const std::string& dir, const WorldModelOptions& options, const RobotModel& robot) {
  namespace fs = std::filesystem;
  HybridMapper mapper(options, robot);
  Impl& m = *mapper.impl_;
  const std::string txt = (fs::path(dir) / "hybrid_map.txt").string();
  std::ifstream is(txt);
  if (!is) throw InputError(txt, "cannot open");
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) -> void { throw InputError(txt + ":" + std::to_string(line_no), what); };
  auto next = [&]() -> std::istringstream {
    if (!std::getline(is, line)) fail("unexpected end of file");
    ++line_no;
    return std::istringstream(line);
  };
  auto real = [&](std::istringstream& ls) {
    std::string tok;
    ls >> tok;
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0') fail("expected a number, got '" + tok + "'");
    return v;
  };
  auto integer = [&](std::istringstream& ls) {
    long long v = 0;
    if (!(ls >> v)) fail("expected an integer");
    return v;
  };
  auto polygon = [&](std::istringstream& ls) {
    const long long k = integer(ls);
    if (k < 0 || k > 100000) fail("bad vertex count");
    Polygon2 p;
    for (long long i = 0; i < k; ++i) {
      const double x = real(ls), y = real(ls);
      p.emplace_back(x, y);
    }
    return p;
  };
  bool has_heights = false;  // version 2 saves each cell's highest band return
  auto expect = [&](std::istringstream& ls, const char* word) {
    std::string w;
    ls >> w;
    if (w != word) fail(std::string("expected '") + word + "', got '" + w + "'");
  };
  {
    auto ls = next();
    std::string magic;
    int version = 0;
    ls >> magic >> version;
    if (magic != "trolleybot-hybrid-map" || (version != 1 && version != 2))
      fail("not a trolleybot hybrid map (version 1 or 2)");
    has_heights = version >= 2;
  }
  OccupancyLayers::State s;
  {
    auto ls = next();
    expect(ls, "grid");
    s.origin = {real(ls), real(ls)};
    s.width = static_cast<int>(integer(ls));
    s.height = static_cast<int>(integer(ls));
    s.scans = static_cast<int>(integer(ls));
    if (s.width < 0 || s.height < 0 || static_cast<int64_t>(s.width) * s.height > 400000000) fail("bad grid size");
  }
  {
    auto ls = next();
    expect(ls, "labels");
    m.mem.label_origin = {real(ls), real(ls)};
    m.mem.label_width = static_cast<int>(integer(ls));
    m.mem.label_height = static_cast<int>(integer(ls));
    if (m.mem.label_width < 0 || m.mem.label_height < 0 ||
        static_cast<int64_t>(m.mem.label_width) * m.mem.label_height > 400000000)
      fail("bad label grid size");
  }
  int next_proposal = 0;
  {
    auto ls = next();
    expect(ls, "counters");
    mapper.map_.scans = static_cast<int>(integer(ls));
    mapper.map_.layout_updates = static_cast<int>(integer(ls));
    mapper.map_.stamp = real(ls);
    m.mem.next_room_id = static_cast<int>(integer(ls));
    m.since_layout = static_cast<int>(integer(ls));
    mapper.warnings_ = static_cast<int>(integer(ls));
    next_proposal = static_cast<int>(integer(ls));
    m.last_base = {real(ls), real(ls)};
  }
  {
    auto ls = next();
    expect(ls, "frozen");
    const long long k = integer(ls);
    for (long long i = 0; i < k; ++i) m.mem.frozen.insert(static_cast<int>(integer(ls)));
  }
  {
    auto ls = next();
    expect(ls, "previous");
    const long long k = integer(ls);
    for (long long i = 0; i < k; ++i) {
      const int id = static_cast<int>(integer(ls));
      m.mem.previous_cells[id] = static_cast<int>(integer(ls));
    }
  }
  std::vector<TrackedProposal> tracks;
  std::vector<Frontier> frontiers;
  std::vector<MapObstacle> layer;
  std::vector<WallSegment> walls;
  int next_obstacle = 1;
  for (;;) {
    auto ls = next();
    std::string kind;
    ls >> kind;
    if (kind == "end") break;
    if (kind == "room") {
      MapRoom r;
      r.id = static_cast<int>(integer(ls));
      r.corridor = integer(ls) != 0;
      r.neighbours = static_cast<int>(integer(ls));
      r.cells = static_cast<int>(integer(ls));
      r.centroid = {real(ls), real(ls)};
      r.complete = integer(ls) != 0;
      ls >> std::ws;
      if (!ls.eof()) r.polygon = polygon(ls);  // saves before the layout's geometry have none
      mapper.map_.rooms.push_back(r);
    } else if (kind == "wall") {
      WallSegment w;
      w.id = static_cast<int>(integer(ls));
      w.a = {real(ls), real(ls)};
      w.b = {real(ls), real(ls)};
      if (w.id <= 0) fail("bad wall segment id");
      walls.push_back(w);
    } else if (kind == "proposal") {
      TrackedProposal t;
      t.id = static_cast<int>(integer(ls));
      const long long st = integer(ls);
      if (st < 0 || st > 3) fail("bad proposal state");
      t.state = static_cast<ProposalState>(st);
      t.centroid = {real(ls), real(ls)};
      t.sightings = static_cast<int>(integer(ls));
      t.first_seen = real(ls);
      t.last_seen = real(ls);
      ShapeFeatures& f = t.last;
      f.points = static_cast<int>(integer(ls));
      f.area = real(ls);
      f.volume = real(ls);
      f.i1 = real(ls);
      f.i2 = real(ls);
      f.centroid = {real(ls), real(ls), real(ls)};
      f.footprint = polygon(ls);
      tracks.push_back(std::move(t));
    } else if (kind == "frontier") {
      Frontier f;
      f.room = static_cast<int>(integer(ls));
      f.target = {real(ls), real(ls)};
      f.cells = polygon(ls);
      frontiers.push_back(std::move(f));
    } else if (kind == "obstacle") {
      mapper.map_.obstacles.push_back(polygon(ls));
    } else if (kind == "obstacle_layer") {
      next_obstacle = static_cast<int>(integer(ls));
      m.since_prune = static_cast<int>(integer(ls));
    } else if (kind == "map_obstacle") {
      MapObstacle o;
      o.id = static_cast<int>(integer(ls));
      o.sightings = static_cast<int>(integer(ls));
      o.first_seen = real(ls);
      o.last_seen = real(ls);
      o.polygon = polygon(ls);
      layer.push_back(std::move(o));
    } else {
      fail("unknown record '" + kind + "'");
    }
  }
  m.tracker.restore(std::move(tracks), next_proposal);
  m.mem.wall_layout.restore(walls);
  mapper.map_.wall_segments = std::move(walls);
  if (!m.obstacle_layer.restore(std::move(layer), next_obstacle))
    fail("an obstacle of the layer is degenerate or its id is not below the next id");
  const std::string bin = (fs::path(dir) / "layers.bin").string();
  std::ifstream bs(bin, std::ios::binary);
  if (!bs) throw InputError(bin, "cannot open");
  const uint64_t cells = static_cast<uint64_t>(s.width) * s.height;
  if (!readBlob(bs, &s.band, cells) || !readBlob(bs, &s.walls, cells) || !readBlob(bs, &s.seen, cells) ||
      !readBlob(bs, &s.near, cells) ||
      !readBlob(bs, &m.mem.labels, static_cast<uint64_t>(m.mem.label_width) * m.mem.label_height) ||
      (has_heights && !readBlob(bs, &s.top, cells)))
    throw InputError(bin, "truncated or does not match hybrid_map.txt's grid");
  if (!m.layers.restore(std::move(s))) throw InputError(bin, "layer sizes do not match");
  std::vector<MapRoom> rooms = mapper.map_.rooms;
  mapper.refreshMap();
  mapper.map_.rooms = rooms;
  mapper.map_.frontiers = std::move(frontiers);  // as of the last layout update, like the saved mapper's
  mapper.map_.obstacle_layer = m.obstacle_layer.obstacles();
  return mapper;
}

}  // namespace trolleybot::world_model
