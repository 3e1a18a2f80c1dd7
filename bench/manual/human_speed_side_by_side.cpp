// A manual benchmark, not part of the build (docs in bench/README.md, "Measured human speed,
// person by person"): the per-person tracker side by side with the one global fit it replaced
// (old_hs.hpp/cpp, extracted from git by human_speed_side_by_side.sh), and the segmentation
// alone side by side with PCL's EuclideanClusterExtraction on the same voxel centres (PCL is no
// dependency of the project: the script needs libpcl-dev installed by hand).
#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <cmath>
#include <set>
#include <tuple>

#include "old_hs.hpp"
#include "perception/human_speed.hpp"

namespace cg = cobot_guard;

namespace {

constexpr double kVoxel = 0.04;

/// `people` bodies (0.4 x 0.32 x 1.68 m boxes, their surface voxels), 1 m apart, all moved one
/// voxel per frame.
std::vector<cg::Voxel> map_of(int people, int k) {
  std::set<std::tuple<long, long, long>> keys;
  std::vector<cg::Voxel> out;
  for (int p = 0; p < people; ++p) {
    const long x0 = 30 - k, y0 = -40 + 25 * p;
    for (long x = x0; x < x0 + 10; ++x) {
      for (long y = y0; y < y0 + 8; ++y) {
        for (long z = 0; z < 42; ++z) {
          const bool surface = x == x0 || x == x0 + 9 || y == y0 || y == y0 + 7 || z == 41;
          if (surface && keys.insert({x, y, z}).second) {
            cg::Voxel v;
            v.c_B = (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5)) * kVoxel;
            out.push_back(v);
          }
        }
      }
    }
  }
  return out;
}

/// Seven capsules, an arm's worth.
std::vector<cg::CapsuleB> robot() {
  std::vector<cg::CapsuleB> r;
  for (int i = 0; i < 7; ++i) {
    cg::CapsuleB c;
    c.a = Eigen::Vector3d(0.1 * i, 0, 0.3 + 0.1 * i);
    c.b = Eigen::Vector3d(0.1 * i + 0.1, 0.05, 0.4 + 0.1 * i);
    c.radius_m = 0.06;
    c.link = static_cast<std::uint16_t>(i + 1);
    r.push_back(c);
  }
  return r;
}

template <class Tracker, class Params>
void per_cloud(benchmark::State& state, Params params, bool fit) {
  const int people = static_cast<int>(state.range(0));
  std::vector<std::vector<cg::Voxel>> frames;
  for (int k = 0; k < 8; ++k)
    frames.push_back(map_of(people, k));
  const std::vector<cg::CapsuleB> caps = robot();
  Tracker t(params, 20000);
  std::int64_t ns = 0;
  int k = 0;
  for (auto _ : state) {
    t.add_frame(ns += 33'333'333, frames[static_cast<std::size_t>(k++ % 8)]);
    if (fit)
      benchmark::DoNotOptimize(t.estimate(caps));
  }
  state.counters["voxels"] = static_cast<double>(frames[0].size());
}

/// A frame added and every kept frame fitted: what the monitor does per cloud.
void BM_GlobalFit(benchmark::State& s) {
  per_cloud<cg::GlobalSpeedTracker>(s, cg::GlobalSpeedParams{6, 2.0, 0.2}, true);
}
void BM_PerPersonFit(benchmark::State& s) {
  per_cloud<cg::HumanSpeedTracker>(s, cg::HumanSpeedParams{6, 2.0, 0.2, kVoxel}, true);
}
/// The frame added alone: the per-person tracker's segmentation and association.
void BM_PerPersonSegmentAndTrack(benchmark::State& s) {
  per_cloud<cg::HumanSpeedTracker>(s, cg::HumanSpeedParams{6, 2.0, 0.2, kVoxel}, false);
}
/// The worst case of strays: 19683 isolated voxels (3 voxels apart), every one a patch of its
/// own (the first 256 judged, the rest unknown), a frame added and fitted.
void BM_PerPersonScattered(benchmark::State& state) {
  std::vector<cg::Voxel> voxels;
  for (int x = 0; x < 27; ++x) {
    for (int y = 0; y < 27; ++y) {
      for (int z = 0; z < 27; ++z) {
        cg::Voxel v;
        v.c_B =
            (Eigen::Vector3d(3 * x, 3 * y - 40, 3 * z) + Eigen::Vector3d::Constant(0.5)) * kVoxel;
        voxels.push_back(v);
      }
    }
  }
  const std::vector<cg::CapsuleB> caps = robot();
  cg::HumanSpeedTracker t(cg::HumanSpeedParams{6, 2.0, 0.2, kVoxel}, 20000);
  std::int64_t ns = 0;
  for (auto _ : state) {
    t.add_frame(ns += 33'333'333, voxels);
    benchmark::DoNotOptimize(t.estimate(caps));
  }
  state.counters["voxels"] = static_cast<double>(voxels.size());
}

/// PCL's Euclidean clustering of the same voxel centres at 2 sqrt(3) voxel edges (it joins
/// every pair the cell grid always joins): the cloud filled, the k-d tree built, the clusters
/// extracted (no tracking).
void BM_PclEuclideanClusters(benchmark::State& state) {
  const std::vector<cg::Voxel> voxels = map_of(static_cast<int>(state.range(0)), 0);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  std::size_t clusters = 0;
  for (auto _ : state) {
    cloud->clear();
    for (const cg::Voxel& v : voxels) {
      cloud->push_back(pcl::PointXYZ(static_cast<float>(v.c_B.x()), static_cast<float>(v.c_B.y()),
                                     static_cast<float>(v.c_B.z())));
    }
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(cloud);
    std::vector<pcl::PointIndices> found;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(2.0 * std::sqrt(3.0) * kVoxel + 1e-4);
    ec.setMinClusterSize(1);
    ec.setMaxClusterSize(1000000);
    ec.setSearchMethod(tree);
    ec.setInputCloud(cloud);
    ec.extract(found);
    clusters = found.size();
    benchmark::DoNotOptimize(found.data());
  }
  state.counters["voxels"] = static_cast<double>(voxels.size());
  state.counters["clusters"] = static_cast<double>(clusters);
}

}  // namespace

BENCHMARK(BM_GlobalFit)->Arg(1)->Arg(2)->Arg(8);
BENCHMARK(BM_PerPersonFit)->Arg(1)->Arg(2)->Arg(8);
BENCHMARK(BM_PerPersonSegmentAndTrack)->Arg(1)->Arg(2)->Arg(8);
BENCHMARK(BM_PerPersonScattered);
BENCHMARK(BM_PclEuclideanClusters)->Arg(1)->Arg(2)->Arg(8);
BENCHMARK_MAIN();
