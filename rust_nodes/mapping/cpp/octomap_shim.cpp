// C interface over Debian's liboctomap (OctoMap 1.9) for the snow_map crate: the OcTree, our
// scan integration (OctoMap's own ray keys and log-odds updates, with the free-space ray cut to
// its last `free_tail` metres), liboctomap's insertPointCloud for comparison, .bt I/O, queries.
#include <octomap/OcTree.h>
#include <octomap/octomap.h>
#include <cmath>
#include <fstream>
#include <new>
#include <cstdint>
#include <utility>
#include <vector>

using octomap::KeyRay;
using octomap::KeySet;
using octomap::OcTree;
using octomap::OcTreeKey;
using octomap::point3d;

static inline uint64_t pack(const OcTreeKey& k) {
  return (uint64_t)k[0] | ((uint64_t)k[1] << 16) | ((uint64_t)k[2] << 32);
}
static inline OcTreeKey unpack(uint64_t p) {
  return OcTreeKey((uint16_t)(p & 0xffff), (uint16_t)((p >> 16) & 0xffff), (uint16_t)((p >> 32) & 0xffff));
}

// Open-addressing hash map from packed keys to a value, cleared in O(1) by a generation
// counter: the per-scan key sets and the leaf cache (OctoMap's KeySet allocates per insert).
template <typename V>
struct FlatMap {
  std::vector<uint64_t> keys;
  std::vector<V> vals;
  std::vector<uint32_t> gen;
  std::vector<uint64_t> order;  // inserted keys, for iteration
  uint32_t cur = 1;
  size_t mask = 0;
  explicit FlatMap(size_t cap_pow2 = 1 << 16) { reset(cap_pow2); }
  void reset(size_t cap) {
    keys.assign(cap, 0);
    vals.assign(cap, V());
    gen.assign(cap, 0);
    mask = cap - 1;
    order.clear();
    cur = 1;
  }
  static inline size_t hash(uint64_t k) { return (size_t)((k * 0x9E3779B97F4A7C15ULL) >> 20); }
  void clear() {
    order.clear();
    if (++cur == 0) {
      std::fill(gen.begin(), gen.end(), 0);
      cur = 1;
    }
  }
  size_t size() const { return order.size(); }
  V* find(uint64_t k) {
    for (size_t i = hash(k) & mask;; i = (i + 1) & mask) {
      if (gen[i] != cur) return nullptr;
      if (keys[i] == k) return &vals[i];
    }
  }
  // inserts (k, v) if absent; returns the slot and whether it was new
  std::pair<V*, bool> insert(uint64_t k, V v) {
    if ((order.size() + 1) * 2 > keys.size()) grow();
    for (size_t i = hash(k) & mask;; i = (i + 1) & mask) {
      if (gen[i] != cur) {
        gen[i] = cur;
        keys[i] = k;
        vals[i] = v;
        order.push_back(k);
        return {&vals[i], true};
      }
      if (keys[i] == k) return {&vals[i], false};
    }
  }
  void grow() {
    std::vector<std::pair<uint64_t, V>> live;
    live.reserve(order.size());
    for (uint64_t k : order) live.emplace_back(k, *find(k));
    reset(keys.size() * 2);
    for (auto& kv : live) insert(kv.first, kv.second);
  }
};

struct SnowOct {
  OcTree tree;
  KeyRay ray;
  FlatMap<char> free_cells, occupied_cells;
  // leaves at full depth by key, valid while the tree is not pruned (lazy updates never prune)
  FlatMap<octomap::OcTreeNode*> leaf_cache;
  explicit SnowOct(double res) : tree(res), leaf_cache(1 << 20) {}
  void drop_cache() { leaf_cache.clear(); }
};

static const size_t LEAF_CACHE_MAX = 1 << 21;

extern "C" {

SnowOct* snow_oct_new(double res) {
  try {
    return new SnowOct(res);
  } catch (...) {
    return nullptr;
  }
}

void snow_oct_free(SnowOct* t) { delete t; }

void snow_oct_set_params(SnowOct* t, double hit, double miss, double cmin, double cmax) {
  t->tree.setProbHit(hit);
  t->tree.setProbMiss(miss);
  t->tree.setClampingThresMin(cmin);
  t->tree.setClampingThresMax(cmax);
}

double snow_oct_resolution(const SnowOct* t) { return t->tree.getResolution(); }
size_t snow_oct_size(const SnowOct* t) { return t->tree.size(); }
size_t snow_oct_memory(const SnowOct* t) { return t->tree.memoryUsage(); }
size_t snow_oct_leaf_count(const SnowOct* t) { return t->tree.getNumLeafNodes(); }
void snow_oct_update_inner(SnowOct* t) { t->tree.updateInnerOccupancy(); }
void snow_oct_prune(SnowOct* t) {
  t->drop_cache();
  t->tree.prune();
}

// Our integration of one scan: end points `pts` (n x 3, odom) seen from `origin`. Beyond
// `max_range` (<= 0: none) a ray is cut there and gives free space only. Free space is cast over
// the last `free_tail` metres before the end point (<= 0: the whole ray, as insertPointCloud).
// Each voxel gets at most one update per scan (an end voxel wins over free), as OctoMap's
// computeUpdate. Returns the number of voxels updated; out: number of hits.
size_t snow_oct_insert_scan(SnowOct* t, const double* pts, size_t n, double ox, double oy, double oz,
                            double max_range, double free_tail, int lazy, size_t* hits_out) {
  OcTree& tree = t->tree;
  t->free_cells.clear();
  t->occupied_cells.clear();
  const point3d origin(ox, oy, oz);
  size_t hits = 0;
  for (size_t i = 0; i < n; ++i) {
    point3d p(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
    point3d d = p - origin;
    double len = d.norm();
    if (!(len > 1e-6) || !std::isfinite(len)) continue;
    bool hit = true;
    if (max_range > 0 && len > max_range) {
      p = origin + d * (max_range / len);
      len = max_range;
      hit = false;
    }
    point3d start = origin;
    if (free_tail > 0 && len > free_tail) start = p - d * (free_tail / d.norm());
    if (tree.computeRayKeys(start, p, t->ray)) {
      for (const OcTreeKey& k : t->ray) t->free_cells.insert(pack(k), 0);
    }
    if (hit) {
      OcTreeKey k;
      if (tree.coordToKeyChecked(p, k)) {
        t->occupied_cells.insert(pack(k), 0);
        ++hits;
      }
    }
  }
  const bool lz = lazy != 0;
  if (!lz) t->drop_cache();  // eager updates may prune leaves away
  if (t->leaf_cache.size() > LEAF_CACHE_MAX) t->drop_cache();
  auto update = [&](uint64_t pk, bool occupied) {
    if (lz) {
      if (octomap::OcTreeNode** c = t->leaf_cache.find(pk)) {
        if (occupied) tree.integrateHit(*c); else tree.integrateMiss(*c);
        return;
      }
    }
    octomap::OcTreeNode* leaf = tree.updateNode(unpack(pk), occupied, lz);
    if (lz && leaf) t->leaf_cache.insert(pk, leaf);
  };
  size_t updated = 0;
  for (uint64_t pk : t->free_cells.order) {
    if (!t->occupied_cells.find(pk)) {
      update(pk, false);
      ++updated;
    }
  }
  for (uint64_t pk : t->occupied_cells.order) {
    update(pk, true);
    ++updated;
  }
  if (hits_out) *hits_out = hits;
  return updated;
}

// liboctomap's own insertPointCloud on the same end points (the benchmark's reference).
void snow_oct_insert_point_cloud(SnowOct* t, const double* pts, size_t n, double ox, double oy, double oz,
                                 double max_range, int lazy, int discretize) {
  t->drop_cache();
  octomap::Pointcloud cloud;
  cloud.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (std::isfinite(pts[3 * i]) && std::isfinite(pts[3 * i + 1]) && std::isfinite(pts[3 * i + 2]))
      cloud.push_back(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
  }
  t->tree.insertPointCloud(cloud, point3d(ox, oy, oz), max_range, lazy != 0, discretize != 0);
}

// Occupancy of the voxel at (x, y, z): 1 and its log-odds when known, 0 when unknown.
int snow_oct_search(const SnowOct* t, double x, double y, double z, float* log_odds) {
  const octomap::OcTreeNode* n = t->tree.search(x, y, z);
  if (!n) return 0;
  *log_odds = n->getLogOdds();
  return 1;
}

// Packed 48-bit key of the voxel at (x, y, z) (OctoMap's coordToKey), or UINT64_MAX outside.
unsigned long long snow_oct_key(const SnowOct* t, double x, double y, double z) {
  OcTreeKey k;
  if (!t->tree.coordToKeyChecked(x, y, z, k)) return ~0ULL;
  return (unsigned long long)k[0] | ((unsigned long long)k[1] << 16) | ((unsigned long long)k[2] << 32);
}

// Leaves, as (x, y, z, size, log_odds) rows into `out` (up to cap rows); returns how many
// exist. occupied_only: leaves above the occupancy threshold only.
size_t snow_oct_leaves(const SnowOct* t, double* out, size_t cap, int occupied_only) {
  size_t i = 0;
  for (auto it = t->tree.begin_leafs(), end = t->tree.end_leafs(); it != end; ++it) {
    if (occupied_only && !t->tree.isNodeOccupied(*it)) continue;
    if (i < cap) {
      double* r = out + 5 * i;
      r[0] = it.getX();
      r[1] = it.getY();
      r[2] = it.getZ();
      r[3] = it.getSize();
      r[4] = it->getLogOdds();
    }
    ++i;
  }
  return i;
}

// .bt (OctoMap's compact binary file, as octomap-tools and octomap_server read it).
int snow_oct_write_binary(SnowOct* t, const char* path) {
  try {
    t->drop_cache();  // writeBinary prunes
    return t->tree.writeBinary(std::string(path)) ? 1 : 0;
  } catch (...) {
    return 0;
  }
}

SnowOct* snow_oct_read_binary(const char* path) {
  try {
    std::ifstream f(path, std::ios_base::in | std::ios_base::binary);
    if (!f.is_open()) return nullptr;
    // readBinary checks the header and fails (false) on anything else
    SnowOct* s = new SnowOct(0.1);
    if (!s->tree.readBinary(f) || s->tree.size() == 0) {
      delete s;
      return nullptr;
    }
    return s;
  } catch (...) {
    return nullptr;
  }
}

}  // extern "C"
