#include "engine/tour/node_cache.hpp"

#include "engine/diag/format.hpp"
#include "engine/maps/levels.hpp"
#include "engine/maps/map_file.hpp"
#include "engine/maps/tiled_map.hpp"
#include "engine/tour/tour.hpp"

#include <algorithm>
#include <map>

namespace occ {

const char* nodeStatusName(NodeStatus s) {
  switch (s) {
    case NodeStatus::Absent:
      return "absent";
    case NodeStatus::Queued:
      return "queued";
    case NodeStatus::Loading:
      return "loading";
    case NodeStatus::Ready:
      return "ready";
    case NodeStatus::Failed:
      return "failed";
  }
  return "absent";
}

std::int64_t renderMapBytesEstimate(const Layout& layout) {
  // RenderMap: RGBA float at the render guard, plus mip levels of a quarter each (a geometric
  // series: 4/3 in all), with a little slack for the levels' own guard bands.
  const std::int64_t base = layout.withGuard(kRenderGuard).texelCount() * 16;
  return base + base / 3 + base / 32 + 4096;
}

std::int64_t loadPeakBytesEstimate(const Layout& layout) {
  // While preparing, the read RGB float image and the RGBA base level coexist.
  return layout.texelCount() * 12 + renderMapBytesEstimate(layout);
}

std::int64_t memorySourceBytes(const Layout& layout) {
  std::int64_t b = 0;
  for (const Layout& l : levelLayouts(layout.withGuard(kRenderGuard))) b += l.texelCount() * 12;
  return b;
}

namespace {
// A tiled map held open: its headers and part tables, the page tables (4 bytes a tile).
constexpr std::int64_t kTiledMapBytes = 64 << 10;
}  // namespace

MapSource fileMapSource() {
  MapSource s;
  s.estimateBytes = [](const std::string& path) {
    const MapHeader h = readMapHeader(path);
    return h.tiled ? kTiledMapBytes : loadPeakBytesEstimate(h.layout);
  };
  s.open = [](const std::string& path) {
    const MapHeader h = readMapHeader(path);
    OpenedMap m;
    m.tiles = openTileSource(path);
    m.memoryBytes = h.tiled ? kTiledMapBytes : memorySourceBytes(m.tiles->levels().front().layout);
    return m;
  };
  return s;
}

namespace {
std::string mib(std::int64_t b) {
  return formatFixed(double(b) / (1024.0 * 1024.0), 1) + " MiB";
}

std::vector<std::string> tourMaps(const Tour& t) {
  std::vector<std::string> p;
  for (const auto& n : t.nodes) p.push_back(n.map);
  return p;
}
}  // namespace

NodeCache::NodeCache(const Tour& tour, NodeCacheOptions options)
    : NodeCache(tourMaps(tour), std::move(options)) {}

NodeCache::NodeCache(std::vector<std::string> mapPaths, NodeCacheOptions options)
    : options_(std::move(options)), paths_(std::move(mapPaths)) {
  if (!options_.source.estimateBytes || (!options_.source.load && !options_.source.open)) {
    const MapSource f = fileMapSource();
    if (!options_.source.estimateBytes) options_.source.estimateBytes = f.estimateBytes;
    if (!options_.source.load && !options_.source.open) options_.source.open = f.open;
  }
  tiles_ = options_.tiles;
  if (!tiles_) {
    ownTiles_ = std::make_unique<TileCache>(kDefaultCacheBytes);
    tiles_ = ownTiles_.get();
  }
  std::map<std::string, int> byPath;
  for (const auto& p : paths_) {
    auto [it, fresh] = byPath.try_emplace(p, int(entries_.size()));
    if (fresh) {
      Entry e;
      e.path = p;
      entries_.push_back(std::move(e));
    }
    nodeEntry_.push_back(it->second);
  }
  stats_.budgetBytes = options_.budgetBytes;
  if (options_.background) thread_ = std::thread([this] { worker(); });
}

NodeCache::~NodeCache() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int NodeCache::entryOf(int node) const {
  if (node < 0 || node >= int(nodeEntry_.size()))
    throw std::out_of_range("node cache: no node " + std::to_string(node) + " (the tour has " +
                            std::to_string(nodeEntry_.size()) + ")");
  return nodeEntry_[node];
}

void NodeCache::touch(Entry& e) {
  e.lastUse = ++tick_;
}

bool NodeCache::reserve(std::unique_lock<std::mutex>&, std::int64_t bytes, int forEntry,
                        bool demand) {
  // Evicts in LRU order. Pass 0: maps neither pinned nor wanted by the current prefetch set;
  // pass 1 (demand loads only): wanted prefetches; pass 2 (demand only): pinned maps too.
  for (int pass = 0; pass < 3 && used_ + bytes > options_.budgetBytes; ++pass) {
    if (pass > 0 && !demand) break;
    for (;;) {
      if (used_ + bytes <= options_.budgetBytes) break;
      int victim = -1;
      for (int i = 0; i < int(entries_.size()); ++i) {
        const Entry& e = entries_[i];
        if (i == forEntry || e.status != NodeStatus::Ready) continue;
        if (pass < 2 && e.pinned) continue;
        if (pass < 1 && e.prefetchWanted) continue;
        if (victim < 0 || e.lastUse < entries_[victim].lastUse) victim = i;
      }
      if (victim < 0) break;
      Entry& v = entries_[victim];
      used_ -= v.bytes;
      v.bytes = 0;
      v.map.reset();
      v.status = NodeStatus::Absent;
      v.loadedByPrefetch = false;
      ++stats_.evictions;
      if (pass == 2) stats_.overBudget = true;
    }
  }
  return used_ + bytes <= options_.budgetBytes;
}

void NodeCache::load(std::unique_lock<std::mutex>& lock, int idx, bool demand) {
  Entry& e = entries_[idx];
  e.status = NodeStatus::Loading;
  const std::string path = e.path;
  lock.unlock();
  std::int64_t need = 0;
  std::string err;
  try {
    need = options_.source.estimateBytes(path);
  } catch (const std::exception& x) {
    err = x.what();
  }
  lock.lock();
  if (err.empty() && need > options_.budgetBytes)
    err = path + ": map needs " + mib(need) + ", more than the node cache's budget of " +
          mib(options_.budgetBytes);
  if (err.empty() && !reserve(lock, need, idx, demand)) {
    if (!demand) {
      // A prefetch that does not fit without evicting what is on screen is simply not done.
      e.status = NodeStatus::Absent;
      changed_.notify_all();
      return;
    }
    // A demand load goes ahead even so (the other memory is held by a load in flight): the
    // frame needs this map, and stats() says the budget was exceeded.
    stats_.overBudget = true;
  }
  if (!err.empty()) {
    e.status = NodeStatus::Failed;
    e.error = err;
    ++stats_.loads;
    changed_.notify_all();
    return;
  }
  used_ += need;
  e.bytes = need;
  stats_.peakMemoryBytes = std::max(stats_.peakMemoryBytes, used_);
  lock.unlock();
  std::shared_ptr<const StreamedMap> map;
  std::int64_t held = 0;
  try {
    OpenedMap m;
    if (options_.source.open) {
      m = options_.source.open(path);
    } else {
      EnvMap env = options_.source.load(path);
      m.memoryBytes = memorySourceBytes(env.layout);
      m.tiles = memoryTileSource(std::move(env), tiles_->tileSize());
    }
    map = tiles_->open(m.tiles);  // reads the coarse levels, which stay resident
    held = m.memoryBytes;
  } catch (const std::exception& x) {
    err = x.what();
    if (err.empty()) err = path + ": map failed to load";
  }
  lock.lock();
  used_ -= e.bytes;
  e.bytes = 0;
  ++stats_.loads;
  if (!map) {
    e.status = NodeStatus::Failed;
    e.error = err;
  } else {
    e.map = std::move(map);
    e.bytes = held;
    used_ += e.bytes;
    e.status = NodeStatus::Ready;
    e.loadedByPrefetch = !demand;
    touch(e);
    // The estimate may be short of the actual size: make room for the difference now.
    if (used_ > options_.budgetBytes) {
      used_ -= e.bytes;
      reserve(lock, e.bytes, idx, demand);
      used_ += e.bytes;
    }
    stats_.peakMemoryBytes = std::max(stats_.peakMemoryBytes, used_);
  }
  changed_.notify_all();
}

void NodeCache::worker() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    const int idx = queue_.front();
    queue_.pop_front();
    if (entries_[idx].status != NodeStatus::Queued) continue;
    workerBusy_ = true;
    load(lock, idx, false);
    workerBusy_ = false;
    changed_.notify_all();
  }
}

std::shared_ptr<const StreamedMap> NodeCache::get(int node) {
  std::lock_guard<std::mutex> lock(mutex_);
  Entry& e = entries_[entryOf(node)];
  if (e.status == NodeStatus::Ready) {
    touch(e);
    if (e.loadedByPrefetch) ++stats_.prefetchHits, e.loadedByPrefetch = false;
    return e.map;
  }
  if (e.status == NodeStatus::Absent && thread_.joinable()) {
    e.status = NodeStatus::Queued;
    queue_.push_front(entryOf(node));
    changed_.notify_all();
  }
  return nullptr;
}

std::shared_ptr<const StreamedMap> NodeCache::wait(int node) {
  std::unique_lock<std::mutex> lock(mutex_);
  const int idx = entryOf(node);
  Entry& e = entries_[idx];
  if (e.status == NodeStatus::Ready) {
    touch(e);
    if (e.loadedByPrefetch) ++stats_.prefetchHits, e.loadedByPrefetch = false;
    return e.map;
  }
  if (e.status == NodeStatus::Failed) return nullptr;
  ++stats_.blockingWaits;
  if (e.status == NodeStatus::Loading) {
    changed_.wait(lock, [&] { return e.status != NodeStatus::Loading; });
    if (e.status == NodeStatus::Ready) {
      touch(e);
      e.loadedByPrefetch = false;
      return e.map;
    }
    if (e.status == NodeStatus::Failed) return nullptr;
  }
  // Absent or Queued (the worker skips entries that are no longer Queued): load it here, now.
  load(lock, idx, true);
  if (e.status == NodeStatus::Ready) {
    touch(e);
    return e.map;
  }
  return nullptr;
}

void NodeCache::prefetch(const std::vector<int>& nodes) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& e : entries_) {
    e.prefetchWanted = false;
    if (e.status == NodeStatus::Queued) e.status = NodeStatus::Absent;
  }
  queue_.clear();
  if (!thread_.joinable()) return;
  for (int n : nodes) {
    const int idx = entryOf(n);
    Entry& e = entries_[idx];
    e.prefetchWanted = true;
    if (e.status == NodeStatus::Absent) {
      e.status = NodeStatus::Queued;
      queue_.push_back(idx);
    }
  }
  changed_.notify_all();
}

void NodeCache::setPinned(const std::vector<int>& nodes) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& e : entries_) e.pinned = false;
  for (int n : nodes) {
    Entry& e = entries_[entryOf(n)];
    e.pinned = true;
    touch(e);
  }
}

void NodeCache::drain() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return stopping_ || (queue_.empty() && !workerBusy_); });
}

NodeStatus NodeCache::status(int node) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_[entryOf(node)].status;
}

std::string NodeCache::error(int node) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_[entryOf(node)].error;
}

NodeCacheStats NodeCache::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  NodeCacheStats s = stats_;
  s.memoryBytes = used_;
  s.resident = 0;
  for (const auto& e : entries_)
    if (e.status == NodeStatus::Ready) ++s.resident;
  return s;
}

}  // namespace occ
