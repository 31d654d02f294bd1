#include "engine/maps/tile_cache.hpp"

#include "engine/maps/map_file.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

namespace occ {

namespace {

// A tile's state, in StreamedMap::state_.
enum State : std::uint8_t { kAbsent, kLoading, kReady, kResident, kPermanent, kFailed };
// The list a slot is on.
constexpr std::uint8_t kInLru = 1, kInReady = 2;

std::string mib(std::int64_t bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
  return b;
}

}  // namespace

// ---- FrameLock ---------------------------------------------------------------------------

void FrameLock::lock_shared() {
  std::unique_lock<std::mutex> lk(m_);
  cv_.wait(lk, [&] { return !writer_ && writersWaiting_ == 0; });
  ++readers_;
}

void FrameLock::unlock_shared() {
  std::lock_guard<std::mutex> lk(m_);
  if (--readers_ == 0) cv_.notify_all();
}

void FrameLock::lock() {
  std::unique_lock<std::mutex> lk(m_);
  ++writersWaiting_;
  cv_.wait(lk, [&] { return !writer_ && readers_ == 0; });
  --writersWaiting_;
  writer_ = true;
}

bool FrameLock::try_lock() {
  std::lock_guard<std::mutex> lk(m_);
  if (writer_ || readers_ > 0) return false;
  writer_ = true;
  return true;
}

void FrameLock::unlock() {
  std::lock_guard<std::mutex> lk(m_);
  writer_ = false;
  cv_.notify_all();
}

// ---- TileUse -----------------------------------------------------------------------------

void TileUse::begin(std::uint32_t tiles) {
  if (tiles > capacity_) {
    for (List* l : {&touched_, &missed_}) {
      l->stamp = std::make_unique<std::atomic<std::uint32_t>[]>(tiles);
      l->keys = std::make_unique<std::atomic<std::uint32_t>[]>(tiles);
      l->sorted.reserve(tiles);
    }
    capacity_ = tiles;
    stamp_ = 0;
  }
  tiles_ = tiles;
  if (++stamp_ == 0) {  // the stamps wrapped: forget them all
    for (List* l : {&touched_, &missed_})
      for (std::uint32_t k = 0; k < capacity_; ++k) l->stamp[k].store(0);
    stamp_ = 1;
  }
  for (List* l : {&touched_, &missed_}) {
    l->count.store(0);
    l->sorted.clear();
  }
}

void TileUse::finish() {
  for (List* l : {&touched_, &missed_}) {
    const std::uint32_t n = std::min(l->count.load(), tiles_);
    l->sorted.clear();
    for (std::uint32_t k = 0; k < n; ++k) l->sorted.push_back(l->keys[k].load());
    std::sort(l->sorted.begin(), l->sorted.end());
  }
}

// ---- StreamedMap -------------------------------------------------------------------------

StreamedMap::StreamedMap(TileCache& cache, std::shared_ptr<const TileSource> source, int id)
    : cache_(&cache), source_(std::move(source)), id_(id) {
  const auto& lv = source_->levels();
  first_.push_back(0);
  for (const TileLevel& l : lv)
    first_.push_back(first_.back() + std::uint32_t(l.tilesX) * std::uint32_t(l.tilesY));
  resident_ = int(lv.size()) - 1;
  while (resident_ > 0 &&
         lv[std::size_t(resident_) - 1].layout.texelCount() <= kResidentLevelTexels)
    --resident_;
  pages_.assign(tileCount(), -1);
  state_.assign(tileCount(), kAbsent);
  slotOf_.assign(tileCount(), -1);
}

StreamedMap::~StreamedMap() {
  cache_->close(*this);
}

StreamedMap::Tile StreamedMap::tile(std::uint32_t key) const {
  const auto it = std::upper_bound(first_.begin(), first_.end(), key);
  Tile t;
  t.level = int(it - first_.begin()) - 1;
  const std::uint32_t rem = key - first_[std::size_t(t.level)];
  const int tx = levels()[std::size_t(t.level)].tilesX;
  t.tx = int(rem % std::uint32_t(tx));
  t.ty = int(rem / std::uint32_t(tx));
  return t;
}

// ---- TileCache: slots --------------------------------------------------------------------

TileCache::TileCache(std::int64_t budgetBytes, int tileSize, int threads)
    : tile_(tileSize), tileTexels_(std::int64_t(tileSize) * tileSize), slots_(0) {
  if (tileSize < 16 || tileSize > 4096 || (tileSize & (tileSize - 1)) != 0)
    throw std::invalid_argument("tile cache: tile size " + std::to_string(tileSize) +
                                " is not a power of two from 16 to 4096");
  const std::int64_t slots = budgetBytes / tileBytes();
  if (slots < 1)
    throw std::invalid_argument("tile cache: a budget of " + mib(budgetBytes) +
                                " holds no tile of " + std::to_string(tileSize) + " x " +
                                std::to_string(tileSize) + " texels (" + mib(tileBytes()) + ")");
  if (slots * tileTexels_ > std::int64_t(INT32_MAX))
    throw std::invalid_argument("tile cache: a budget of " + mib(budgetBytes) +
                                " is more than the 32768 MiB one cache can address");
  slots_ = int(slots);
  poolBytes_ = std::size_t(slots) * std::size_t(tileBytes());
  // Address space only: a page costs memory once a decoded tile is written into it.
  void* p = mmap(nullptr, poolBytes_, PROT_READ | PROT_WRITE,
                 MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (p == MAP_FAILED)
    throw std::runtime_error("tile cache: cannot reserve " + mib(std::int64_t(poolBytes_)) +
                             " of address space");
  pool_ = static_cast<float*>(p);
  slot_.resize(std::size_t(slots_));
  stats_.budgetBytes = this->budgetBytes();
  const int n = threads > 0 ? threads : std::max(1, int(std::thread::hardware_concurrency()));
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { worker(); });
}

TileCache::~TileCache() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : workers_) t.join();
  munmap(pool_, poolBytes_);
}

void TileCache::unlink(std::int32_t s) {
  Slot& sl = slot_[std::size_t(s)];
  if (sl.list == 0) return;
  SlotList& l = sl.list == kInLru ? lru_ : ready_;
  (sl.prev >= 0 ? slot_[std::size_t(sl.prev)].next : l.head) = sl.next;
  (sl.next >= 0 ? slot_[std::size_t(sl.next)].prev : l.tail) = sl.prev;
  sl.prev = sl.next = -1;
  sl.list = 0;
  --l.size;
}

void TileCache::link(std::uint8_t list, std::int32_t s) {
  unlink(s);
  Slot& sl = slot_[std::size_t(s)];
  SlotList& l = list == kInLru ? lru_ : ready_;
  sl.prev = l.tail;
  sl.next = -1;
  (l.tail >= 0 ? slot_[std::size_t(l.tail)].next : l.head) = s;
  l.tail = s;
  sl.list = list;
  ++l.size;
}

void TileCache::freeSlot(std::int32_t s) {
  unlink(s);
  slot_[std::size_t(s)] = Slot{};
  free_.push_back(s);
}

std::int64_t TileCache::available(std::uint32_t pinFrom, bool reclaim) const {
  std::int64_t n = std::int64_t(free_.size()) + (slots_ - highWater_);
  if (reclaim) n += ready_.size;
  // The LRU list is ordered by lastUse: the evictable tiles are its head.
  for (std::int32_t s = lru_.head; s >= 0 && slot_[std::size_t(s)].lastUse < pinFrom;
       s = slot_[std::size_t(s)].next)
    ++n;
  return n;
}

std::int32_t TileCache::acquire(std::uint32_t pinFrom, bool reclaim,
                                std::vector<Eviction>& evicted) {
  std::int32_t s = -1;
  if (!free_.empty()) {
    s = free_.back();
    free_.pop_back();
  } else if (highWater_ < slots_) {
    s = highWater_++;
  } else if (lru_.head >= 0 && slot_[std::size_t(lru_.head)].lastUse < pinFrom) {
    s = lru_.head;
    Slot& sl = slot_[std::size_t(s)];
    unlink(s);
    sl.map->state_[sl.key] = kAbsent;
    sl.map->slotOf_[sl.key] = -1;
    evicted.push_back({sl.map, sl.key});  // its page table entry, cleared before the decode
    ++stats_.evictions;
  } else if (reclaim && ready_.head >= 0) {  // decoded, never published: no frame sees it
    s = ready_.head;
    Slot& sl = slot_[std::size_t(s)];
    unlink(s);
    sl.map->state_[sl.key] = kAbsent;
    sl.map->slotOf_[sl.key] = -1;
    ++stats_.evictions;
  } else {
    return -1;
  }
  const std::int64_t inUse = highWater_ - std::int64_t(free_.size());
  stats_.peakBytes = std::max(stats_.peakBytes, inUse * tileBytes());
  return s;
}

std::size_t TileCache::schedule(StreamedMap& map, std::span<const std::uint32_t> keys,
                                std::uint32_t pinFrom, bool urgent) {
  std::vector<Eviction> evicted;
  std::vector<std::int32_t> jobs;
  for (std::uint32_t key : keys) {
    if (map.state_[key] != kAbsent) continue;
    const std::int32_t s = acquire(pinFrom, urgent, evicted);
    if (s < 0) break;
    Slot& sl = slot_[std::size_t(s)];
    sl = Slot{};
    sl.map = &map;
    sl.key = key;
    map.state_[key] = kLoading;
    map.slotOf_[key] = s;
    jobs.push_back(s);
  }
  if (!evicted.empty()) {  // no frame may see the slots before they are rewritten
    std::lock_guard<FrameLock> x(frameLock_);
    for (const Eviction& e : evicted) e.map->pages_[e.key] = -1;
  }
  for (std::int32_t s : jobs) (urgent ? urgent_ : jobs_).push_back(s);
  if (!jobs.empty()) cv_.notify_all();
  return jobs.size();
}

bool TileCache::publishSlots(const std::vector<std::int32_t>& slots, bool permanent, bool wait) {
  if (slots.empty()) return true;
  {
    std::unique_lock<FrameLock> x(frameLock_, std::defer_lock);
    if (wait)
      x.lock();
    else if (!x.try_lock())
      return false;
    for (std::int32_t s : slots) {
      const Slot& sl = slot_[std::size_t(s)];
      sl.map->pages_[sl.key] = std::int32_t(std::int64_t(s) * tileTexels_);
    }
  }
  for (std::int32_t s : slots) {
    Slot& sl = slot_[std::size_t(s)];
    sl.map->state_[sl.key] = permanent ? kPermanent : kResident;
    sl.lastUse = frame_;
    if (permanent) {
      unlink(s);
      ++permanentSlots_;
    } else {
      link(kInLru, s);
    }
  }
  return true;
}

// ---- TileCache: decoding -----------------------------------------------------------------

bool TileCache::runOneJob(std::unique_lock<std::mutex>& lk) {
  std::int32_t s;
  if (!urgent_.empty()) {
    s = urgent_.front();
    urgent_.pop_front();
  } else if (!jobs_.empty()) {
    s = jobs_.front();
    jobs_.pop_front();
  } else {
    return false;
  }
  Slot& sl = slot_[std::size_t(s)];
  const std::shared_ptr<const TileSource> src = sl.map->source_;
  const StreamedMap::Tile t = sl.map->tile(sl.key);
  ++decoding_;
  lk.unlock();
  bool ok = true;
  std::string err;
  try {
    src->readTile(t.level, t.tx, t.ty, pool_ + std::size_t(s) * std::size_t(tileTexels_) * 4);
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  } catch (...) {
    ok = false;
  }
  if (!ok && err.empty())
    err = src->name() + ": level " + std::to_string(t.level) + " tile (" + std::to_string(t.tx) +
          ", " + std::to_string(t.ty) + ") could not be read";
  lk.lock();
  --decoding_;
  if (sl.orphan) {
    freeSlot(s);
  } else if (ok) {
    sl.map->state_[sl.key] = kReady;
    link(kInReady, s);
    ++stats_.tilesRead;
    stats_.bytesRead += tileBytes();
  } else {
    StreamedMap& m = *sl.map;
    m.state_[sl.key] = kFailed;
    m.slotOf_[sl.key] = -1;
    m.errors_[sl.key] = err;
    errors_.push_back(err);
    ++stats_.failures;
    freeSlot(s);
  }
  cv_.notify_all();
  return true;
}

template <class Done>
void TileCache::waitUntil(std::unique_lock<std::mutex>& lk, Done done) {
  while (!done())
    if (!runOneJob(lk)) cv_.wait(lk);
}

void TileCache::worker() {
  std::unique_lock<std::mutex> lk(mu_);
  while (!stop_)
    if (!runOneJob(lk)) cv_.wait(lk);
}

// ---- TileCache: the frame protocol -------------------------------------------------------

std::vector<std::int32_t> TileCache::readySlots(const StreamedMap& map,
                                                std::span<const std::uint32_t> keys) const {
  std::vector<std::int32_t> ready;
  for (std::uint32_t k : keys)
    if (map.state_[k] == kReady) ready.push_back(map.slotOf_[k]);
  return ready;
}

std::string TileCache::takeFailure(const StreamedMap& map, std::span<const std::uint32_t> keys) {
  // The exception reports these: takeErrors does not report them again.
  std::string first;
  for (std::uint32_t k : keys)
    if (map.state_[k] == kFailed) {
      const std::string& e = map.errors_.at(k);
      std::erase(errors_, e);
      if (first.empty()) first = e;
    }
  return first;
}

TileBudgetError TileCache::budgetError(const StreamedMap& map, std::size_t more,
                                       const char* what) const {
  const std::int64_t inUse = highWater_ - std::int64_t(free_.size());
  const std::int64_t kept =
      inUse - (available(frame_, true) - std::int64_t(free_.size()) - (slots_ - highWater_));
  const std::int64_t needed = (kept + std::int64_t(more)) * tileBytes();
  return TileBudgetError(map.source().name() + ": " + what + " needs " + mib(needed) +
                             " of tiles resident at once (" + std::to_string(kept + more) +
                             " tiles of " + std::to_string(tile_) + " x " + std::to_string(tile_) +
                             "), more than the tile cache's budget of " + mib(budgetBytes()),
                         needed);
}

std::shared_ptr<const StreamedMap> TileCache::open(std::shared_ptr<const TileSource> source,
                                                   bool coarseLevelsNow) {
  if (!source) throw std::invalid_argument("tile cache: no tile source");
  if (source->tileSize() != tile_)
    throw std::invalid_argument(
        source->name() + ": tiles of " + std::to_string(source->tileSize()) +
        " texels, but the tile cache holds tiles of " + std::to_string(tile_) +
        " (maps opened together need one tile size)");
  std::unique_ptr<StreamedMap> map;
  {
    std::lock_guard<std::mutex> lk(mu_);
    map.reset(new StreamedMap(*this, std::move(source), int(maps_.size())));
    maps_.push_back(map.get());
  }
  if (!coarseLevelsNow) return std::shared_ptr<const StreamedMap>(map.release());
  std::vector<std::uint32_t> keys;
  for (std::uint32_t k = map->firstTile(map->residentLevel()); k < map->tileCount(); ++k)
    keys.push_back(k);
  std::string failure;
  {
    std::unique_lock<std::mutex> lk(mu_);
    if (std::int64_t(keys.size()) > available(frame_, true))
      throw budgetError(*map, keys.size(), "its always-resident coarse levels");
    schedule(*map, keys, frame_, true);
    waitUntil(lk, [&] {
      return std::none_of(keys.begin(), keys.end(),
                          [&](std::uint32_t k) { return map->state_[k] == kLoading; });
    });
    publishSlots(readySlots(*map, keys), true);
    failure = takeFailure(*map, keys);
  }
  if (!failure.empty()) throw MapError(failure);
  return std::shared_ptr<const StreamedMap>(map.release());
}

void TileCache::close(StreamedMap& map) {
  std::lock_guard<std::mutex> lk(mu_);
  for (std::uint32_t k = 0; k < map.tileCount(); ++k) {
    const std::int32_t s = map.slotOf_[k];
    if (s < 0) continue;
    if (map.state_[k] == kLoading) {  // the decoder frees it
      slot_[std::size_t(s)].orphan = true;
      slot_[std::size_t(s)].map = nullptr;
      continue;
    }
    if (map.state_[k] == kPermanent) --permanentSlots_;
    freeSlot(s);
  }
  // Queued decodes of it are dropped now; one under way frees its slot when it ends.
  for (std::deque<std::int32_t>* q : {&urgent_, &jobs_})
    std::erase_if(*q, [&](std::int32_t s) {
      if (!slot_[std::size_t(s)].orphan) return false;
      freeSlot(s);
      return true;
    });
  maps_[std::size_t(map.id_)] = nullptr;
}

void TileCache::touch(const StreamedMap& map, std::span<const std::uint32_t> keys) {
  std::lock_guard<std::mutex> lk(mu_);
  for (std::uint32_t k : keys) {
    if (map.state_[k] != kResident) continue;
    const std::int32_t s = map.slotOf_[k];
    slot_[std::size_t(s)].lastUse = frame_;
    link(kInLru, s);
  }
}

void TileCache::request(const StreamedMap& map, std::span<const std::uint32_t> keys) {
  std::lock_guard<std::mutex> lk(mu_);
  // Pinned: touched in this frame or the last completed one.
  schedule(const_cast<StreamedMap&>(map), keys, frame_ - 1, false);
}

int TileCache::publish(int maxTiles, bool inOrder) {
  std::unique_lock<std::mutex> lk(mu_);
  struct Pending {
    int map;
    std::uint32_t key;
  };
  std::vector<Pending> cand;
  for (std::int32_t s = 0; s < highWater_; ++s) {
    const Slot& sl = slot_[std::size_t(s)];
    if (!sl.map || sl.orphan) continue;
    const std::uint8_t st = sl.map->state_[sl.key];
    if (st == kReady || (inOrder && st == kLoading)) cand.push_back({sl.map->id_, sl.key});
  }
  std::sort(cand.begin(), cand.end(), [](const Pending& a, const Pending& b) {
    return a.map != b.map ? a.map < b.map : a.key < b.key;
  });
  if (int(cand.size()) > maxTiles) cand.resize(std::size_t(std::max(maxTiles, 0)));
  auto state = [&](const Pending& p) -> int {
    const StreamedMap* m = maps_[std::size_t(p.map)];
    return m ? m->state_[p.key] : -1;
  };
  if (inOrder)
    waitUntil(lk, [&] {
      return std::none_of(cand.begin(), cand.end(),
                          [&](const Pending& p) { return state(p) == kLoading; });
    });
  std::vector<std::int32_t> slots;
  for (const Pending& p : cand)
    if (state(p) == kReady) slots.push_back(maps_[std::size_t(p.map)]->slotOf_[p.key]);
  // A streaming publication never waits for a frame in progress on another thread (the viewer's
  // at-rest cast takes hundreds of milliseconds, and this holds the mutex every decoder needs):
  // the tiles stay decoded and go out with the next call.
  if (!publishSlots(slots, false, inOrder)) return 0;
  return int(slots.size());
}

void TileCache::load(const StreamedMap& cmap, std::span<const std::uint32_t> keys) {
  const auto t0 = std::chrono::steady_clock::now();
  StreamedMap& map = const_cast<StreamedMap&>(cmap);
  std::string failure;
  {
    std::unique_lock<std::mutex> lk(mu_);
    for (std::uint32_t k : keys)
      if (map.state_[k] == kFailed) throw MapError(map.errors_.at(k));
    std::size_t absent = 0;
    for (std::uint32_t k : keys) absent += map.state_[k] == kAbsent;
    if (std::int64_t(absent) > available(frame_, true)) throw budgetError(map, absent, "the view");
    schedule(map, keys, frame_, true);
    waitUntil(lk, [&] {
      return std::none_of(keys.begin(), keys.end(),
                          [&](std::uint32_t k) { return map.state_[k] == kLoading; });
    });
    publishSlots(readySlots(map, keys), false);
    failure = takeFailure(map, keys);
    for (std::uint32_t k : keys)
      if (map.state_[k] == kResident) {
        const std::int32_t s = map.slotOf_[k];
        slot_[std::size_t(s)].lastUse = frame_;
        link(kInLru, s);
      }
    stats_.waitSeconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (!failure.empty()) throw MapError(failure);
}

void TileCache::endFrame() {
  std::lock_guard<std::mutex> lk(mu_);
  ++frame_;
}

std::uint32_t TileCache::frame() const {
  std::lock_guard<std::mutex> lk(mu_);
  return frame_;
}

bool TileCache::resident(const StreamedMap& map, std::uint32_t key) const {
  std::lock_guard<std::mutex> lk(mu_);
  return map.state_[key] == kResident || map.state_[key] == kPermanent;
}

int TileCache::pendingLoads() const {
  std::lock_guard<std::mutex> lk(mu_);
  // The queues hold no orphan (close drops them); a decode under way counts until it ends.
  return int(urgent_.size() + jobs_.size()) + decoding_ + ready_.size;
}

TileCache::Stats TileCache::stats() const {
  std::lock_guard<std::mutex> lk(mu_);
  Stats s = stats_;
  s.residentBytes = (highWater_ - std::int64_t(free_.size())) * tileBytes();
  s.permanentBytes = permanentSlots_ * tileBytes();
  return s;
}

std::vector<std::string> TileCache::takeErrors() {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<std::string> e;
  e.swap(errors_);
  return e;
}

}  // namespace occ
