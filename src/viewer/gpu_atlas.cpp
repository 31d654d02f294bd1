// The GPU renderer's tile atlas and page tables (gpu_atlas.hpp).
#include "src/viewer/gpu_atlas.hpp"

#include "engine/render/streamed_render.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <mutex>
#include <shared_mutex>
#include <string>

namespace occ::viewer {

namespace {

void clearGlErrors() {
  while (glGetError() != GL_NO_ERROR) {
  }
}

std::string mib(std::int64_t bytes) {
  return std::to_string(bytes >> 20) + " MiB";
}

}  // namespace

GpuAtlas::GpuAtlas(std::int64_t budgetBytes, int tileSize, bool failAllocation)
    : budget_(budgetBytes), tile_(tileSize), side_(tileSize + 2 * kBorder) {
  GLint maxTexture = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxTexture);
  const std::int64_t slotBytes = std::int64_t(side_) * side_ * 16;
  const std::int64_t fit = budgetBytes / slotBytes;
  const int perSide = std::max(1, int(maxTexture) / side_);
  cols_ = int(std::min<std::int64_t>(perSide, fit));
  maxRows_ = cols_ > 0 ? int(std::min<std::int64_t>(perSide, fit / cols_)) : 0;
  if (cols_ < 1 || maxRows_ < 1)
    throw GpuError("a tile of " + std::to_string(side_) + " x " + std::to_string(side_) +
                   " texels does not fit the GPU memory budget of " + mib(budgetBytes));
  // Rows of slots for kInitialBytes first; more as tiles arrive (grow), up to the budget.
  rows_ = int(std::clamp<std::int64_t>(kInitialBytes / slotBytes / cols_, 1, maxRows_));
  slots_.resize(std::size_t(cols_) * maxRows_);
  for (int s = rows_ * cols_ - 1; s >= 0; --s) free_.push_back(s);
  atlas_ = allocate(failAllocation ? maxTexture + 1 : cols_ * side_, rows_ * side_);
}

GLuint GpuAtlas::allocate(int w, int h) {
  clearGlErrors();
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
    glDeleteTextures(1, &t);
    throw GpuError("the tile atlas (" + std::to_string(w) + " x " + std::to_string(h) +
                   " RGBA32F) cannot be allocated (GL error " + std::to_string(unsigned(e)) + ")");
  }
  return t;
}

// Twice the rows (at most maxRows_), the slots in use copied over on the GPU.
void GpuAtlas::grow() {
  const int rows = std::min(maxRows_, rows_ * 2);
  const GLuint t = allocate(cols_ * side_, rows * side_);
  GLuint fbo = 0;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, atlas_, 0);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glBindTexture(GL_TEXTURE_2D, t);
  glCopyTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 0, 0, cols_ * side_, rows_ * side_);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fbo);
  const GLenum e = glGetError();
  glDeleteTextures(1, &atlas_);
  atlas_ = t;
  if (e != GL_NO_ERROR)
    throw GpuError("the tile atlas cannot be copied (GL error " + std::to_string(unsigned(e)) +
                   ")");
  for (int s = rows * cols_ - 1; s >= rows_ * cols_; --s) free_.push_back(s);
  rows_ = rows;
}

GpuAtlas::~GpuAtlas() {
  for (auto& m : maps_)
    if (m->texture) glDeleteTextures(1, &m->texture);
  if (atlas_) glDeleteTextures(1, &atlas_);
}

std::int64_t GpuAtlas::pageTableBytes() const {
  std::int64_t b = 0;
  for (const auto& m : maps_) b += std::int64_t(m->page.size()) * 4;
  return b;
}

int GpuAtlas::residentSlots() const {
  return slotCount() - int(free_.size());
}

void GpuAtlas::freeMap(MapState& m) {
  for (std::size_t s = 0; s < slots_.size(); ++s)
    if (slots_[s].map == &m) slots_[s] = Slot{}, free_.push_back(std::int32_t(s));
  if (m.texture) glDeleteTextures(1, &m.texture), m.texture = 0;
}

void GpuAtlas::beginFrame() {
  ++frame_;
  missing_ = uploaded_ = 0;
  evictable_.clear();
  evictableBuilt_ = false;
  for (auto& m : maps_)
    if (m->map.expired()) freeMap(*m);
  maps_.erase(
      std::remove_if(maps_.begin(), maps_.end(), [](const auto& m) { return m->map.expired(); }),
      maps_.end());
}

// A free slot, else the least recently drawn one no frame in progress draws (its tile leaves its
// page table); -1 when there is none.
std::int32_t GpuAtlas::acquire() {
  if (free_.empty() && rows_ < maxRows_) grow();
  if (!free_.empty()) {
    const std::int32_t s = free_.back();
    free_.pop_back();
    return s;
  }
  if (!evictableBuilt_) {
    for (std::size_t s = 0; s < slots_.size(); ++s)
      if (slots_[s].map && !slots_[s].permanent && slots_[s].lastUse < frame_)
        evictable_.push_back(std::int32_t(s));
    std::sort(evictable_.begin(), evictable_.end(), [&](std::int32_t a, std::int32_t b) {
      return slots_[std::size_t(a)].lastUse > slots_[std::size_t(b)].lastUse;
    });
    evictableBuilt_ = true;
  }
  while (!evictable_.empty()) {
    const std::int32_t s = evictable_.back();
    evictable_.pop_back();
    Slot& sl = slots_[std::size_t(s)];
    if (!sl.map || sl.permanent || sl.lastUse >= frame_) continue;
    sl.map->page[sl.key] = -1;
    sl.map->dirty = true;
    sl = Slot{};
    return s;
  }
  return -1;
}

void GpuAtlas::addWithNeighbours(const StreamedMap& map, std::uint32_t key,
                                 std::vector<std::uint32_t>& to, std::vector<std::uint32_t>& marks,
                                 std::uint32_t mark) {
  const StreamedMap::Tile t = map.tile(key);
  const TileLevel& lv = map.levels()[std::size_t(t.level)];
  for (int ty = std::max(0, t.ty - 1); ty <= std::min(lv.tilesY - 1, t.ty + 1); ++ty)
    for (int tx = std::max(0, t.tx - 1); tx <= std::min(lv.tilesX - 1, t.tx + 1); ++tx) {
      const std::uint32_t k = map.key(t.level, tx, ty);
      if (marks[k] != mark) marks[k] = mark, to.push_back(k);
    }
}

bool GpuAtlas::neighboursResident(const StreamedMap& map, std::uint32_t key) const {
  const StreamedMap::Tile t = map.tile(key);
  const TileLevel& lv = map.levels()[std::size_t(t.level)];
  const std::int32_t* pages = map.pages(t.level);
  for (int ty = std::max(0, t.ty - 1); ty <= std::min(lv.tilesY - 1, t.ty + 1); ++ty)
    for (int tx = std::max(0, t.tx - 1); tx <= std::min(lv.tilesX - 1, t.tx + 1); ++tx)
      if (pages[ty * lv.tilesX + tx] < 0) return false;
  return true;
}

bool GpuAtlas::stage(MapState& m, const StreamedMap& map, std::uint32_t key, bool permanent) {
  const std::int32_t s = acquire();
  if (s < 0) return false;
  slots_[std::size_t(s)] = {&m, key, frame_, permanent};
  m.page[key] = s;  // written to the texture by flush, with the tile
  m.dirty = true;
  staged_.push_back({s, key});
  const std::size_t at = staging_.size();
  staging_.resize(at + std::size_t(side_) * side_ * 4, 0.0f);
  float* dst = staging_.data() + at;
  const StreamedMap::Tile t = map.tile(key);
  const TileLevel& lv = map.levels()[std::size_t(t.level)];
  const std::int32_t* pages = map.pages(t.level);
  const float* pool = map.cache().pool();
  const int T = tile_, B = kBorder;
  // Row by row: the texels of the tile row above / this / below, in three runs (the left
  // neighbour's last B columns, the tile's T, the right neighbour's first B). Runs outside the
  // level stay zero: the sampler clamps its taps to the level, so none is ever read.
  for (int y = -B; y < T + B; ++y) {
    const int ty = t.ty + (y < 0 ? -1 : y >= T ? 1 : 0), row = (y + T) % T;
    if (ty < 0 || ty >= lv.tilesY) continue;
    float* out = dst + std::size_t(y + B) * side_ * 4;
    const struct {
      int dx, from, count, to;
    } runs[3] = {{-1, T - B, B, 0}, {0, 0, T, B}, {1, 0, B, T + B}};
    for (const auto& r : runs) {
      const int tx = t.tx + r.dx;
      if (tx < 0 || tx >= lv.tilesX) continue;
      const std::int32_t off = pages[ty * lv.tilesX + tx];
      if (off < 0) continue;  // not reached: neighboursResident
      std::memcpy(out + std::size_t(r.to) * 4,
                  pool + (std::size_t(off) + std::size_t(row) * T + std::size_t(r.from)) * 4,
                  std::size_t(r.count) * 16);
    }
  }
  return true;
}

void GpuAtlas::flush() {
  if (!staged_.empty()) {
    glBindTexture(GL_TEXTURE_2D, atlas_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    for (std::size_t k = 0; k < staged_.size(); ++k) {
      const int s = staged_[k].slot;
      glTexSubImage2D(GL_TEXTURE_2D, 0, (s % cols_) * side_, (s / cols_) * side_, side_, side_,
                      GL_RGBA, GL_FLOAT, staging_.data() + k * std::size_t(side_) * side_ * 4);
    }
    uploaded_ += int(staged_.size());
    staged_.clear();
    staging_.clear();
  }
  for (auto& m : maps_) {
    if (!m->dirty || !m->texture) continue;
    const int rows = int((m->page.size() + kPageRow - 1) / kPageRow);
    // The page vector is padded to whole rows (stateOf).
    glBindTexture(GL_TEXTURE_2D, m->texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, kPageRow, rows, GL_RED_INTEGER, GL_INT, m->page.data());
    m->dirty = false;
  }
}

GpuAtlas::MapState& GpuAtlas::stateOf(const std::shared_ptr<const StreamedMap>& map) {
  for (auto& m : maps_)
    if (m->key == map.get() && !m->map.expired()) return *m;
  if (map->cache().tileSize() != tile_)
    throw GpuError("a map of tiles of " + std::to_string(map->cache().tileSize()) +
                   " in an atlas of tiles of " + std::to_string(tile_));
  auto st = std::make_unique<MapState>();
  MapState& m = *st;
  m.map = map;
  m.key = map.get();
  const std::size_t tiles = map->tileCount();
  const int rows = int((tiles + kPageRow - 1) / kPageRow);
  m.page.assign(std::size_t(rows) * kPageRow, -1);
  m.needMark.assign(tiles, 0);
  m.cacheMark.assign(tiles, 0);
  clearGlErrors();
  glGenTextures(1, &m.texture);
  glBindTexture(GL_TEXTURE_2D, m.texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32I, kPageRow, rows, 0, GL_RED_INTEGER, GL_INT, nullptr);
  maps_.push_back(std::move(st));
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    throw GpuError("a page table of " + std::to_string(tiles) +
                   " tiles cannot be allocated (GL error " + std::to_string(unsigned(e)) + ")");
  // The coarsest levels, resident in the cache since the map opened: in the atlas for good.
  {
    std::shared_lock lock(map->cache().frameLock());
    for (std::uint32_t k = map->firstTile(map->residentLevel()); k < tiles; ++k)
      if (!stage(m, *map, k, true)) {
        const std::uint32_t need = std::uint32_t(tiles) - map->firstTile(map->residentLevel());
        staged_.clear(), staging_.clear();
        freeMap(m);
        maps_.pop_back();
        throw GpuError("the coarsest levels of a map (" + std::to_string(need) +
                       " tiles) do not fit the GPU memory budget of " + mib(budget_));
      }
  }
  flush();
  return m;
}

void GpuAtlas::findNeeds(MapState& m, const StreamedMap& map, const Camera& camera, int level,
                         int w, int h) {
  const TileLevel& lv = map.levels()[std::size_t(level)];
  const int W = lv.layout.width(), H = lv.layout.height(),
            shift = std::countr_zero(unsigned(tile_));
  // A grid of rays no further apart than an eighth of a tile in pixels (8 at 64): with each
  // tile's neighbours, every pixel's footprint lies in a tile of the set wherever a pixel spans
  // up to 4 texels (the caster's level keeps it near 1, the layouts stretch it up to 2).
  const int step = std::clamp(tile_ / 8, 1, 8);
  ++mark_;
  need_.clear();
  mapPixelGrid(lv.layout, camera, w, h, step, false, [&](const float* px, const float* py, int n) {
    for (int k = 0; k < n; ++k) {
      // NaN-safe: a NaN lands on 0.
      const float fx = std::clamp(px[k] - 0.5f, 0.0f, float(W - 1));
      const float fy = std::clamp(py[k] - 0.5f, 0.0f, float(H - 1));
      const int tx = std::min(int(fx >= 0.0f ? fx : 0.0f) >> shift, lv.tilesX - 1);
      const int ty = std::min(int(fy >= 0.0f ? fy : 0.0f) >> shift, lv.tilesY - 1);
      addWithNeighbours(map, map.key(level, tx, ty), need_, m.needMark, mark_);
    }
  });
}

GLuint GpuAtlas::prepare(const std::shared_ptr<const StreamedMap>& mapPtr, const Camera& camera,
                         int level, int w, int h, bool wait) {
  MapState& m = stateOf(mapPtr);
  const StreamedMap& map = *mapPtr;
  TileCache& cache = map.cache();
  if (level >= map.residentLevel()) return m.texture;  // in the atlas for good
  findNeeds(m, map, camera, level, w, h);
  absent_.clear();
  for (std::uint32_t k : need_) {
    const std::int32_t s = m.page[k];
    if (s >= 0)
      slots_[std::size_t(s)].lastUse = frame_;
    else
      absent_.push_back(k);
  }
  // What the cache must hold to upload them: each with its neighbours (their texels border it).
  cacheNeed_.clear();
  for (std::uint32_t k : absent_) addWithNeighbours(map, k, cacheNeed_, m.cacheMark, mark_);
  std::sort(cacheNeed_.begin(), cacheNeed_.end());
  if (wait && !cacheNeed_.empty()) {
    try {
      cache.load(map, cacheNeed_);
    } catch (const std::exception& e) {
      throw GpuError(std::string("tiles for the GPU: ") + e.what());
    }
  }
  int budget = wait ? int(absent_.size()) : kUploadsPerFrame - uploaded_;
  int left = 0;
  touch_.clear(), request_.clear();
  {
    std::shared_lock lock(cache.frameLock());
    for (std::uint32_t k : absent_) {
      if (budget > 0 && neighboursResident(map, k) && stage(m, map, k, false)) {
        --budget;
        continue;
      }
      ++left;
    }
    if (!wait)
      for (std::uint32_t k : cacheNeed_) {
        const StreamedMap::Tile t = map.tile(k);
        const int tx = t.tx, ty = t.ty;
        (map.pages(t.level)[ty * map.levels()[std::size_t(t.level)].tilesX + tx] >= 0 ? touch_
                                                                                      : request_)
            .push_back(k);
      }
  }
  missing_ += left;
  if (!wait) {
    cache.touch(map, touch_);
    cache.request(map, request_);
  }
  flush();
  return m.texture;
}

}  // namespace occ::viewer
