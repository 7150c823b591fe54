// The mission journal's writer (issue #34, docs/PERFORMANCE.md): one
// snapshot of an office-sized mission (the map's layers 3.7 MB, the
// simulator's state 290 KB, the small records) written whole against written
// as its changes since the snapshot before (JournalOptions), in the same run.
// Between two snapshots the layers change as a LiDAR scan changes them: a few
// thousand bytes in a band of rows (office seed 1 at 300 s: 2 756 bytes in
// 297 of 7 152 chunks of 512 bytes). Each iteration is submit + flush: the
// writer's thread builds the files, writes and fsyncs them, renames and
// replaces CURRENT. The counters say what reached the disk.
//
//   build/bench/journal_bench [--benchmark_repetitions=5]

#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "common/archive.h"
#include "nodes/journal.h"

namespace {

using trolleybot::nodes::JournalOptions;
using trolleybot::nodes::JournalWriter;
using trolleybot::nodes::SnapshotFiles;

std::string patterned(size_t size, uint32_t seed) {
  std::string s(size, '\0');
  for (char& c : s) {
    seed = seed * 1664525u + 1013904223u;
    c = static_cast<char>(seed >> 24);
  }
  return s;
}

/// A scan's worth of change: `bytes` cells flipped within a band of rows
/// (the layers are row-major grids about 1 000 cells wide).
void scanChanges(std::string* layers, uint32_t* seed, int bytes) {
  *seed = *seed * 1664525u + 1013904223u;
  const size_t band = 200 * 1000;  // 200 rows of 1 000 cells
  const size_t from = (*seed >> 8) % (layers->size() - band);
  for (int i = 0; i < bytes; ++i) {
    *seed = *seed * 1664525u + 1013904223u;
    (*layers)[from + (*seed >> 8) % band] ^= 0x3c;
  }
}

void BM_JournalSnapshot(benchmark::State& state) {
  const bool deltas = state.range(0) != 0;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("trolleybot_journal_bench_" + std::to_string(deltas))).string();
  std::filesystem::remove_all(dir);
  JournalOptions options;
  if (!deltas) options.max_chain = 0;
  std::string layers = patterned(3'661'356, 1);
  std::string sim = patterned(294'015, 2);
  uint32_t seed = 3;
  double stamp = 0.0;
  {
    JournalWriter w(dir, options);
    for (auto _ : state) {
      state.PauseTiming();
      scanChanges(&layers, &seed, 2756);
      sim[(seed >> 4) % sim.size()] ^= 1;
      SnapshotFiles files{{"mission.bin", patterned(2582, seed)},
                          {"sim.bin", sim},
                          {"run.bin", patterned(4924, seed + 1)},
                          {"hybrid_map.txt", patterned(44'236, seed + 2)},
                          {"layers.bin", layers}};
      state.ResumeTiming();
      w.submit(std::move(files), stamp);
      w.flush();
      stamp += 10.0;
    }
    const JournalWriter::Stats st = w.stats();
    double written = 0.0;
    for (int64_t b : st.written_bytes) written += static_cast<double>(b);
    state.counters["written_KB"] = written / 1000.0 / static_cast<double>(st.written_bytes.size());
    state.counters["deltas"] = st.deltas;
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_JournalSnapshot)->ArgName("deltas")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(40);

/// The delta alone: compare the layers with the snapshot before, chunk by chunk.
void BM_MakeDelta(benchmark::State& state) {
  std::string before = patterned(3'661'356, 1);
  std::string after = before;
  uint32_t seed = 3;
  scanChanges(&after, &seed, 2756);
  const uint32_t crc = trolleybot::crc32(before.data(), before.size());
  for (auto _ : state) {
    auto d = trolleybot::nodes::makeJournalDelta("snap-000001", before, crc, after, 512);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_MakeDelta)->Unit(benchmark::kMillisecond);

/// CRC-32 of the layers (CURRENT names every file's): trolleybot::crc32,
/// eight bytes a step, against the bytewise table loop it replaced.
void BM_Crc32(benchmark::State& state) {
  const std::string layers = patterned(3'661'356, 1);
  for (auto _ : state) benchmark::DoNotOptimize(trolleybot::crc32(layers.data(), layers.size()));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(layers.size()));
}
BENCHMARK(BM_Crc32)->Unit(benchmark::kMillisecond);

void BM_Crc32Bytewise(benchmark::State& state) {
  uint32_t table[256];
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  const std::string layers = patterned(3'661'356, 1);
  for (auto _ : state) {
    uint32_t crc = ~0u;
    for (unsigned char b : layers) crc = table[(crc ^ b) & 0xFF] ^ (crc >> 8);
    benchmark::DoNotOptimize(~crc);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(layers.size()));
}
BENCHMARK(BM_Crc32Bytewise)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
