#include "r3m/stylize/history.h"

namespace r3m {

namespace {

// Chunk and offset of entry i: chunk k starts at kFirst * (2^k - 1).
struct Place {
  std::size_t chunk, offset;
};
Place place_of(std::size_t i, std::size_t first) {
  const std::size_t q = i / first + 1;
  const auto chunk = static_cast<std::size_t>(63 - __builtin_clzll(q));
  return {chunk, i - first * ((std::size_t{1} << chunk) - 1)};
}

}  // namespace

IterationHistory::IterationHistory(const std::vector<IterationLog>& logs) {
  for (const IterationLog& log : logs) push_back(log);
}

IterationLog& IterationHistory::slot(std::size_t i) const {
  const Place p = place_of(i, kFirstChunk);
  return store_->chunks[p.chunk][p.offset];
}

const IterationLog& IterationHistory::operator[](std::size_t i) const { return slot(i); }

void IterationHistory::push_back(IterationLog log) {
  if (!store_ || store_->length != size_) {
    // A copy appended past our end (or nothing is stored yet): continue on
    // a private copy so entries that copy sees never change.
    IterationHistory own;
    own.store_ = std::make_shared<Store>();
    for (std::size_t i = 0; i < size_; ++i) own.push_back(slot(i));
    *this = std::move(own);
  }
  const Place p = place_of(size_, kFirstChunk);
  auto& chunk = store_->chunks[p.chunk];
  if (!chunk) chunk.reset(new IterationLog[kFirstChunk << p.chunk]);
  chunk[p.offset] = std::move(log);
  store_->length = ++size_;
}

std::vector<IterationLog> IterationHistory::to_vector() const { return {begin(), end()}; }

}  // namespace r3m
