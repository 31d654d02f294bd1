// The process's one tile cache: every streamed map's tiles live in one pool of
// equal slots of T x T RGBA float texels, reserved with mmap up to the budget and touched only as
// slots are first used, so the texel memory of all tiles never exceeds the budget and the
// process's resident memory grows only with use. A slot is addressed by a 32-bit texel offset
// into the pool; a streamed map has a page table per level (one int32 per tile: the tile's
// offset, or -1 when it is not resident), which is what the ray caster reads.
//
// Concurrency: page tables and the texels of published slots change only under the frame lock
// held exclusively; a frame holds it shared for its whole duration. Tiles are decoded by a pool
// of background threads into slots no page table points at, and published (page table entries
// set, evictions applied) in short exclusive sections. Every other piece of state is behind the
// cache's mutex. So a frame never sees a slot being written.
//
// Eviction: least recently used first, by the frame number a tile was last touched in. Tiles
// touched in the current or the last completed frame are pinned: a background load that finds
// only pinned tiles waits (the frame then draws coarser) instead of exceeding the budget. The
// coarsest levels of every map (kResidentLevelTexels) are read when the map opens and never
// evicted. A tile that fails to decode is remembered and not read again; its error is reported
// once (takeErrors).
#pragma once

#include "engine/maps/tile_source.hpp"

#include <atomic>
#include <climits>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

namespace occ {

// `--memory` of the commands: the budget of the tile cache, 1 GiB unless told.
inline constexpr std::int64_t kDefaultCacheBytes = std::int64_t(1024) << 20;

// A level of at most this many texels, and every coarser one, is loaded when its map opens and
// stays resident: 4 MiB of a cross map at any size (its 512 x 330 level and the smaller ones:
// 75 tiles of 64), so every view always has something to draw and a zoomed-out view needs no
// reads at all.
inline constexpr std::int64_t kResidentLevelTexels = std::int64_t(1) << 18;

// A shared / exclusive lock that prefers writers: a publication waits only for the frames in
// progress, never for a stream of frames that overlap each other (glibc's rwlock lets readers
// starve writers). Meets std::shared_lock's and std::unique_lock's requirements.
class FrameLock {
 public:
  void lock_shared();
  void unlock_shared();
  void lock();
  bool try_lock();  // exclusive, only if no frame holds it now
  void unlock();

 private:
  std::mutex m_;
  std::condition_variable cv_;
  int readers_ = 0, writersWaiting_ = 0;
  bool writer_ = false;
};

// The tiles a frame needs do not fit the budget: neededBytes is the smallest budget that holds
// them (with everything else the frame pins).
struct TileBudgetError : std::runtime_error {
  TileBudgetError(const std::string& what, std::int64_t needed)
      : std::runtime_error(what), neededBytes(needed) {}
  std::int64_t neededBytes;
};

// The tiles one frame of one streamed map touched (sampled from) and missed (wanted but not
// resident), each listed once, filled by the ray caster from all its threads without locks or
// allocation. Reused frame after frame: begin() allocates only when the map has more tiles than
// any map before.
class TileUse {
 public:
  TileUse() = default;
  TileUse(const TileUse&) = delete;
  TileUse& operator=(const TileUse&) = delete;

  // Starts a frame of a map of `tiles` tiles (StreamedMap::tileCount), forgetting the last one.
  void begin(std::uint32_t tiles);
  // Thread-safe and lock-free; key < tiles.
  void touch(std::uint32_t key) noexcept { add(key, touched_); }
  void miss(std::uint32_t key) noexcept { add(key, missed_); }
  // Ends the frame: sorts both lists (after the frame's threads are done, never during).
  void finish();
  // Ascending after finish().
  std::span<const std::uint32_t> touched() const { return touched_.sorted; }
  std::span<const std::uint32_t> missed() const { return missed_.sorted; }

 private:
  struct List {
    std::unique_ptr<std::atomic<std::uint32_t>[]> stamp;  // per tile: the frame it was last added
    std::unique_ptr<std::atomic<std::uint32_t>[]> keys;
    std::atomic<std::uint32_t> count{0};
    std::vector<std::uint32_t> sorted;
  };
  void add(std::uint32_t key, List& l) noexcept {
    if (l.stamp[key].load(std::memory_order_relaxed) == stamp_) return;
    if (l.stamp[key].exchange(stamp_, std::memory_order_relaxed) == stamp_) return;
    l.keys[l.count.fetch_add(1, std::memory_order_relaxed)].store(key, std::memory_order_relaxed);
  }
  std::uint32_t tiles_ = 0, capacity_ = 0, stamp_ = 0;
  List touched_, missed_;
};

class TileCache;

// A map whose texels stream through a TileCache (TileCache::open). Its tiles are numbered
// across levels: key = firstTile(level) + ty * tilesX + tx.
class StreamedMap {
 public:
  StreamedMap(const StreamedMap&) = delete;
  StreamedMap& operator=(const StreamedMap&) = delete;
  ~StreamedMap();  // frees its slots (the cache must outlive it)

  const TileSource& source() const { return *source_; }
  TileCache& cache() const { return *cache_; }
  const std::vector<TileLevel>& levels() const { return source_->levels(); }
  int levelCount() const { return int(levels().size()); }
  // Levels from this one to the coarsest are always resident.
  int residentLevel() const { return resident_; }
  std::uint32_t tileCount() const { return first_.back(); }
  std::uint32_t firstTile(int level) const { return first_[std::size_t(level)]; }
  std::uint32_t key(int level, int tx, int ty) const {
    return firstTile(level) + std::uint32_t(ty * levels()[std::size_t(level)].tilesX + tx);
  }
  struct Tile {
    int level = 0, tx = 0, ty = 0;
  };
  Tile tile(std::uint32_t key) const;
  // Level `level`'s page table: per tile (row-major, tilesX a row) its texel offset in the
  // cache's pool, or -1. Read only while holding cache().frameLock() shared.
  const std::int32_t* pages(int level) const { return pages_.data() + firstTile(level); }

 private:
  friend class TileCache;
  StreamedMap(TileCache& cache, std::shared_ptr<const TileSource> source, int id);

  TileCache* cache_;
  std::shared_ptr<const TileSource> source_;
  int id_ = 0, resident_ = 0;
  std::vector<std::uint32_t> first_;  // levelCount + 1 entries
  std::vector<std::int32_t> pages_;   // written under the cache's mutex and the frame lock
  std::vector<std::uint8_t> state_;   // TileCache's per-tile state, under its mutex
  std::vector<std::int32_t> slotOf_;  // the slot of a tile that has one, under the mutex
  std::unordered_map<std::uint32_t, std::string> errors_;  // failed tiles' messages
};

class TileCache {
 public:
  struct Stats {
    std::int64_t budgetBytes = 0;
    std::int64_t residentBytes = 0;   // slots holding a tile (resident, loading or unpublished)
    std::int64_t peakBytes = 0;       // the most residentBytes has been
    std::int64_t permanentBytes = 0;  // of which the always-resident coarse levels
    std::int64_t tilesRead = 0;       // tiles decoded
    std::int64_t bytesRead = 0;       // texel bytes decoded (tilesRead * tileBytes())
    double waitSeconds = 0;           // spent in load() (the commands' deterministic frames)
    std::int64_t evictions = 0, failures = 0;
  };

  // budgetBytes: the texel memory of all tiles (rounded down to whole slots; at least one slot,
  // at most 2^31 texels = 32 GiB). tileSize: the tile side of every map opened (a power of two,
  // 16 to 4096). threads: background decoders (0: one per core). Throws std::invalid_argument.
  TileCache(std::int64_t budgetBytes, int tileSize = kDefaultTileSize, int threads = 0);
  ~TileCache();  // every map must have been released before
  TileCache(const TileCache&) = delete;
  TileCache& operator=(const TileCache&) = delete;

  int tileSize() const { return tile_; }
  std::int64_t tileBytes() const { return tileTexels_ * 16; }
  std::int64_t budgetBytes() const { return std::int64_t(slots_) * tileBytes(); }
  int slotCount() const { return slots_; }
  // Texel offset 0 of the pool (RGBA float texels).
  const float* pool() const { return pool_; }
  FrameLock& frameLock() const { return frameLock_; }

  // Opens a map over `source` and reads its resident levels (in parallel, now). Throws
  // std::invalid_argument when the source's tiles are not tileSize() (the cache does not adapt
  // tile sizes: every map of a process is written with the same --tile), the source's error
  // (MapError) when a resident tile cannot be read, TileBudgetError when the resident levels do
  // not fit beside what is pinned.
  // coarseLevelsNow false: the resident levels are not read now, nor kept: they load as any
  // other tile when a frame asks for them. Only for a map drawn by renderFrameWaiting alone
  // (occ render's one frame, which rarely samples them), never for a streaming frame, which
  // needs them to fall back on.
  std::shared_ptr<const StreamedMap> open(std::shared_ptr<const TileSource> source,
                                          bool coarseLevelsNow = true);

  // After a frame (never while holding the frame lock):
  // The tiles it sampled: most recently used now, pinned through the next frame.
  void touch(const StreamedMap& map, std::span<const std::uint32_t> keys);
  // Background loads of the tiles it missed, in ascending key order while slots can be had
  // (free, or evicting tiles not pinned); the rest are dropped (the next frame asks again).
  // Never waits for a decode; waits for frames in progress only when it evicts.
  void request(const StreamedMap& map, std::span<const std::uint32_t> keys);
  // Publishes at most maxTiles decoded tiles, ordered by map (open order), then key. inOrder:
  // the first maxTiles of all pending loads in that order, waiting for their decodes, so that
  // which tiles appear in which frame does not depend on timing. Without inOrder it publishes
  // nothing (returns 0) while another thread's frame is in progress, instead of waiting for it.
  // Returns the number published.
  int publish(int maxTiles = INT_MAX, bool inOrder = false);
  // Reads `keys` (in parallel, on the decoders and this thread), publishes them and touches
  // them; may evict any tile not touched in the current frame. Throws TileBudgetError when they
  // do not fit beside this frame's tiles, the tile's MapError when one cannot be read (now or
  // before). Its time counts in Stats::waitSeconds.
  void load(const StreamedMap& map, std::span<const std::uint32_t> keys);
  // Ends the frame: tiles touched in it stay pinned through the next one.
  void endFrame();
  std::uint32_t frame() const;

  bool resident(const StreamedMap& map, std::uint32_t key) const;
  // Tiles of every map that a later publish() may still make resident: queued or being decoded
  // (request, load, open), or decoded and not yet published. 0: nothing arrives until something
  // new is requested (a streaming frame that lacks tiles then waits in vain: the window stops
  // casting again). Thread-safe.
  int pendingLoads() const;
  Stats stats() const;
  // Errors of tiles that failed to decode since the last call, each reported once.
  std::vector<std::string> takeErrors();

 private:
  friend class StreamedMap;
  struct Slot {
    StreamedMap* map = nullptr;  // null: free, or its map was closed while it loaded
    std::uint32_t key = 0, lastUse = 0;
    std::int32_t prev = -1, next = -1;  // its list (LRU or ready), oldest first
    std::uint8_t list = 0;              // 0: none, 1: LRU (resident), 2: ready (unpublished)
    bool orphan = false;
  };
  struct SlotList {
    std::int32_t head = -1, tail = -1, size = 0;
  };
  struct Eviction {
    StreamedMap* map;
    std::uint32_t key;
  };

  void close(StreamedMap& map);
  // Slots a load can have: free ones, resident tiles last used before pinFrom and, when
  // `reclaim`, decoded tiles not yet published (no frame sees them).
  std::int64_t available(std::uint32_t pinFrom, bool reclaim) const;
  std::int32_t acquire(std::uint32_t pinFrom, bool reclaim, std::vector<Eviction>& evicted);
  void freeSlot(std::int32_t s);
  void unlink(std::int32_t s);
  void link(std::uint8_t list, std::int32_t s);  // at the tail (the newest) of list 1 or 2
  // Assigns slots to the absent tiles of keys (as many as can be had) and queues their decodes;
  // urgent: a load someone waits for (which may reclaim unpublished tiles).
  std::size_t schedule(StreamedMap& map, std::span<const std::uint32_t> keys, std::uint32_t pinFrom,
                       bool urgent);
  // False (nothing published) when !wait and a frame holds the frame lock.
  bool publishSlots(const std::vector<std::int32_t>& slots, bool permanent, bool wait = true);
  std::vector<std::int32_t> readySlots(const StreamedMap& map,
                                       std::span<const std::uint32_t> keys) const;
  std::string takeFailure(const StreamedMap& map, std::span<const std::uint32_t> keys);
  bool runOneJob(std::unique_lock<std::mutex>& lk);
  template <class Done>
  void waitUntil(std::unique_lock<std::mutex>& lk, Done done);
  void worker();
  TileBudgetError budgetError(const StreamedMap& map, std::size_t more, const char* what) const;

  int tile_;
  std::int64_t tileTexels_;
  int slots_;
  float* pool_ = nullptr;
  std::size_t poolBytes_ = 0;

  mutable std::mutex mu_;
  std::condition_variable cv_;  // a job queued or finished, or stop
  mutable FrameLock frameLock_;
  std::vector<Slot> slot_;
  std::vector<std::int32_t> free_;
  std::int32_t highWater_ = 0;  // slots never used lie above
  SlotList lru_, ready_;
  std::deque<std::int32_t> urgent_, jobs_;
  int decoding_ = 0;                // jobs taken off the queues whose decode has not ended
  std::vector<StreamedMap*> maps_;  // by id; null once closed
  std::uint32_t frame_ = 2;         // a slot's lastUse starts at 0: never touched
  std::int64_t permanentSlots_ = 0;
  std::vector<std::string> errors_;
  Stats stats_;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace occ
