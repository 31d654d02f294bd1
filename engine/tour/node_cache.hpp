// The node cache of a walkthrough: the maps of a tour's nodes, opened lazily as StreamedMaps of
// the process's one TileCache (engine/maps/tile_cache.hpp), the least recently used closed first,
// the neighbours of the current node opened by one background thread. Opening a tiled map reads
// its headers and its always-resident coarse levels, never the whole map: the tiles a view needs
// at its level stream through the TileCache (within its own budget) as frames ask for them, and
// prefetching a neighbour means its coarse levels (here) and the tiles of each link's arrival view
// (Session). A frame never waits for an open (get() never blocks); only the target of a
// transition that is not open yet is waited for (wait()), and then for that one map only: wait()
// opens it in the calling thread instead of queueing behind prefetches.
//
// The cache's own budget counts what the maps hold outside the tile pool: a map that is not tiled
// (a scanline map, a plain 2:1 EXR, a map made in memory) is read whole and held with its levels;
// a tiled map holds only its headers and page tables. Memory is accounted before an open starts:
// it reserves the map's estimated peak, evicting least recently used maps to make room, and keeps
// the actual size once done. So memoryBytes() never exceeds the budget, except when the pinned
// maps alone (those on screen) need more, which the caller can see in stats().overBudget.
#pragma once

#include "engine/maps/env_map.hpp"
#include "engine/maps/tile_cache.hpp"
#include "engine/maps/tile_source.hpp"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace occ {

struct Tour;

inline constexpr std::int64_t kDefaultCacheBudget = std::int64_t(1) << 30;  // 1 GiB

// A map opened for the cache: its tiles, and the bytes it holds outside the tile pool.
struct OpenedMap {
  std::shared_ptr<const TileSource> tiles;
  std::int64_t memoryBytes = 0;
};

// How the cache opens a map, so tests can inject tiny in-memory maps, failures and slow loads.
// The functions are called from the background thread or the thread calling wait(), never
// concurrently for the same path; they may throw (the node then shows the message). `open`, when
// set, is used; otherwise `load` reads a whole map, served from memory (memoryTileSource).
struct MapSource {
  // The peak bytes opening `path` needs outside the tile pool: cheap.
  std::function<std::int64_t(const std::string& path)> estimateBytes;
  std::function<EnvMap(const std::string& path)> load;
  std::function<OpenedMap(const std::string& path)> open;
};

// Maps from OCC map files: estimate from readMapHeader, open with openTileSource (a tiled map:
// its headers; any other map read whole).
MapSource fileMapSource();

// The bytes a memory tile source of this layout holds (RGB float, every mip level).
std::int64_t memorySourceBytes(const Layout& layout);

// The memory a map of this layout needs once prepared for rendering (RenderMap: RGBA float with
// the render guard band, plus mip levels), and the peak while it is read and prepared.
std::int64_t renderMapBytesEstimate(const Layout& layout);
std::int64_t loadPeakBytesEstimate(const Layout& layout);

enum class NodeStatus { Absent, Queued, Loading, Ready, Failed };
const char* nodeStatusName(NodeStatus s);

struct NodeCacheOptions {
  std::int64_t budgetBytes = kDefaultCacheBudget;
  // The process's tile cache, which must outlive the node cache; null: the node cache makes its
  // own of kDefaultCacheBytes (tests, tools).
  TileCache* tiles = nullptr;
  MapSource source;        // empty functions: fileMapSource()
  bool background = true;  // false: no prefetch thread (prefetch() is ignored); for tools
};

struct NodeCacheStats {
  std::int64_t memoryBytes = 0;      // resident and reserved now
  std::int64_t peakMemoryBytes = 0;  // the most ever resident and reserved at once
  std::int64_t budgetBytes = 0;
  int resident = 0;  // maps in memory
  int loads = 0;     // maps loaded (successfully or not)
  int evictions = 0;
  int prefetchHits = 0;     // get()/wait() served by a map the background thread had loaded
  int blockingWaits = 0;    // wait() calls that had to wait for (or do) a load
  bool overBudget = false;  // pinned maps alone exceeded the budget at some point
};

class NodeCache {
 public:
  // One entry per node (index = the node's index in its tour), keyed by map path: nodes that
  // share a map file share one copy in memory.
  NodeCache(std::vector<std::string> mapPaths, NodeCacheOptions options = {});
  NodeCache(const Tour& tour, NodeCacheOptions options = {});
  ~NodeCache();  // stops and joins the background thread
  NodeCache(const NodeCache&) = delete;
  NodeCache& operator=(const NodeCache&) = delete;

  int size() const { return int(paths_.size()); }

  // The node's map if it is open, else nullptr (and, if it is not open or queued, queues it for
  // the background thread). Never blocks on a load. Marks it most recently used.
  std::shared_ptr<const StreamedMap> get(int node);
  // The node's map, opening it now in this thread if it is neither open nor being opened
  // (waiting for the background thread only when that one is already opening it). nullptr when
  // the open failed: error(node) says why.
  std::shared_ptr<const StreamedMap> wait(int node);
  // Whether a background thread opens prefetched maps (NodeCacheOptions::background).
  bool background() const { return thread_.joinable(); }
  // The tile cache every map streams through.
  TileCache& tiles() const { return *tiles_; }

  // Replaces the background queue with these nodes (in order), skipping those in memory.
  // Prefetches never evict pinned maps nor each other.
  void prefetch(const std::vector<int>& nodes);
  // The maps on screen: never evicted by prefetches; evicted by a wait() only when nothing else
  // can make room.
  void setPinned(const std::vector<int>& nodes);
  // Blocks until the background queue is empty and no background load runs (tests, benchmarks).
  void drain();

  NodeStatus status(int node) const;
  std::string error(int node) const;  // the failure's message ("" unless Failed)
  NodeCacheStats stats() const;
  std::int64_t budgetBytes() const { return options_.budgetBytes; }

 private:
  struct Entry {
    std::string path;
    NodeStatus status = NodeStatus::Absent;
    std::shared_ptr<const StreamedMap> map;
    std::string error;
    std::int64_t bytes = 0;     // resident, or reserved while loading
    std::uint64_t lastUse = 0;  // LRU tick
    bool pinned = false;
    bool prefetchWanted = false;  // in the current prefetch set
    bool loadedByPrefetch = false;
  };

  int entryOf(int node) const;
  void touch(Entry& e);
  // Makes room for `bytes` more; returns false when it cannot without breaking the rules of
  // `demand` (demand loads may evict pinned maps, prefetches may not, nor each other).
  bool reserve(std::unique_lock<std::mutex>& lock, std::int64_t bytes, int forEntry, bool demand);
  void load(std::unique_lock<std::mutex>& lock, int entry, bool demand);
  void worker();

  NodeCacheOptions options_;
  std::unique_ptr<TileCache> ownTiles_;  // destroyed after every entry's map
  TileCache* tiles_ = nullptr;
  std::vector<std::string> paths_;  // per node
  std::vector<int> nodeEntry_;      // node -> entry index
  std::vector<Entry> entries_;      // per distinct map path
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<int> queue_;  // entry indices for the background thread
  bool stopping_ = false;
  bool workerBusy_ = false;
  std::uint64_t tick_ = 0;
  std::int64_t used_ = 0;
  NodeCacheStats stats_;
  std::thread thread_;
};

}  // namespace occ
