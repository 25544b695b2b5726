// Corner merging in streaming passes. A single hash table over all points
// costs one cache miss per corner once it outgrows the cache (binary STL
// read at a third of its small-file speed at 50 MB). Here every pass reads
// its input in order and writes to at most `buckets` sequential streams:
//   1. corners are scattered into buckets by their hash's top bits;
//   2. each bucket, a few thousand corners, is merged in a small table,
//      giving each corner the first corner with the same point;
//   3. those (corner, first) pairs are scattered back by corner number into
//      ranges, so writing them in corner order stays inside one range;
//   4. one pass in corner order numbers each first occurrence.
#include "corner_merge.h"

#include <algorithm>
#include <cstring>

namespace r3m::mesh_io {

namespace {

constexpr std::size_t kBucketCorners = 2048;  // a bucket's table: 64 KB
constexpr std::uint32_t kNoCorner = 0xffffffffu;

struct Keyed {
  std::uint32_t bits[3];
  std::uint32_t corner;
};

struct FirstOf {
  std::uint32_t corner;
  std::uint32_t first;  ///< earliest corner with the same point
};

std::uint64_t hash(const std::uint32_t (&b)[3]) {
  std::uint64_t h = b[0] * 0x9E3779B97F4A7C15ull ^ b[1] * 0xC2B2AE3D27D4EB4Full ^ b[2] * 0x165667B19E3779F9ull;
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  return h ^ (h >> 33);
}

bool same(const std::uint32_t (&a)[3], const std::uint32_t (&b)[3]) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

// Bucket starts of a stable counting scatter of `n` items into `buckets`.
template <typename BucketOf>
std::vector<std::size_t> bucket_starts(std::size_t n, std::size_t buckets, BucketOf bucket_of) {
  std::vector<std::size_t> start(buckets + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[bucket_of(i) + 1];
  for (std::size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  return start;
}

// The scatter itself: item_of(i) for every i < n, grouped by bucket_of(i)
// at the starts bucket_starts gave, in the order of i within each group.
template <typename T, typename BucketOf, typename ItemOf>
std::vector<T> scatter(std::size_t n, const std::vector<std::size_t>& start, BucketOf bucket_of, ItemOf item_of) {
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  std::vector<T> out(n);
  for (std::size_t i = 0; i < n; ++i) out[next[bucket_of(i)]++] = item_of(i);
  return out;
}

Vec3 keyed_point(Vec3 p) {
  for (int a = 0; a < 3; ++a) p[a] = p[a] == 0.f ? 0.f : p[a];  // -0 is 0
  return p;
}

// Pass 1: corners as keys, grouped by the top `64 - shift` bits of their
// hash (one group when shift is 64).
std::vector<Keyed> scatter_by_hash(const std::vector<Vec3>& corners, int shift, std::vector<std::size_t>& start) {
  auto key_of = [&](std::size_t c) {
    Keyed k;
    std::memcpy(k.bits, keyed_point(corners[c]).data(), sizeof k.bits);
    k.corner = static_cast<std::uint32_t>(c);
    return k;
  };
  std::vector<std::uint32_t> bucket(corners.size(), 0);
  if (shift < 64) {
    for (std::size_t c = 0; c < corners.size(); ++c) bucket[c] = static_cast<std::uint32_t>(hash(key_of(c).bits) >> shift);
  }
  auto bucket_of = [&](std::size_t c) { return bucket[c]; };
  start = bucket_starts(corners.size(), std::size_t{1} << (64 - shift), bucket_of);
  return scatter<Keyed>(corners.size(), start, bucket_of, key_of);
}

// Pass 2: within each bucket (in corner order, the scatter being stable),
// the first corner holding each point.
std::vector<FirstOf> first_corners(const std::vector<Keyed>& keyed, const std::vector<std::size_t>& start) {
  std::vector<FirstOf> out(keyed.size());
  std::vector<Keyed> table;
  for (std::size_t b = 0; b + 1 < start.size(); ++b) {
    std::size_t size = 16;
    while (size < 2 * (start[b + 1] - start[b])) size *= 2;
    table.assign(size, Keyed{{0, 0, 0}, kNoCorner});
    const std::size_t mask = size - 1;
    for (std::size_t i = start[b]; i < start[b + 1]; ++i) {
      const Keyed& k = keyed[i];
      std::size_t s = hash(k.bits) & mask;
      while (table[s].corner != kNoCorner && !same(table[s].bits, k.bits)) s = (s + 1) & mask;
      if (table[s].corner == kNoCorner) table[s] = k;
      out[i] = {k.corner, table[s].corner};
    }
  }
  return out;
}

// Pass 3: first[c] for every corner, written range by range.
std::vector<std::uint32_t> in_corner_order(const std::vector<FirstOf>& pairs, int range_bits) {
  const std::size_t ranges = (pairs.size() >> range_bits) + 1;
  auto range_of = [&](std::size_t i) { return pairs[i].corner >> range_bits; };
  const std::vector<std::size_t> start = bucket_starts(pairs.size(), ranges, range_of);
  const std::vector<FirstOf> grouped =
      scatter<FirstOf>(pairs.size(), start, range_of, [&](std::size_t i) { return pairs[i]; });
  std::vector<std::uint32_t> first(pairs.size());
  for (const FirstOf& p : grouped) first[p.corner] = p.first;
  return first;
}

}  // namespace

MergedCorners merge_corners(const std::vector<Vec3>& corners) {
  int bucket_bits = 0;
  while ((kBucketCorners << bucket_bits) < corners.size()) ++bucket_bits;
  std::vector<std::size_t> start;
  const std::vector<Keyed> keyed = scatter_by_hash(corners, 64 - bucket_bits, start);
  const std::vector<std::uint32_t> first = in_corner_order(first_corners(keyed, start), 12);  // 16 KB ranges

  MergedCorners out;
  out.indices.resize(corners.size());
  for (std::size_t c = 0; c < corners.size(); ++c) {  // pass 4: a first corner is a new vertex
    if (first[c] == c) {
      out.indices[c] = static_cast<std::int64_t>(out.positions.size());
      out.positions.push_back(Vec3(keyed_point(corners[c])));
    } else {
      out.indices[c] = out.indices[first[c]];
    }
  }
  return out;
}

}  // namespace r3m::mesh_io
