#pragma once
/// What each iteration measured, and the run's append-only log of it that
/// every snapshot shares (copying it is O(1), not O(iterations)).
#include <array>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace r3m {

/// What one iteration measured.
struct IterationLog {
  int64_t iteration = 0;                ///< 1-based
  double loss = 0;                      ///< total loss
  std::map<std::string, double> terms;  ///< "full", "local", "displ", "density"
  double lambda = 1;                    ///< displacement schedule weight
  double learning_rate = 0;             ///< after the schedule
  std::size_t vertices = 0, faces = 0;  ///< base mesh after this iteration
  /// The remesh pass of this iteration, if it had one (all zero otherwise):
  /// what the viewer plots per pass, so a run shows that its remeshing
  /// goes on after the first pass.
  struct RemeshCounts {
    bool pass = false;  ///< a pass ran (it may have changed nothing)
    std::size_t splits = 0, collapses = 0, flips = 0;
  } remesh;
  /// Wall seconds per stage, forward: nsf, render, guidance, density;
  /// backward, each stage on its own: guidance_backward (CLIP and
  /// augmentation, or the target's own renders; plus the density energy),
  /// render_backward (rasterizer), nsf_backward, adam; backward = the sum of
  /// those four; then remesh.
  std::map<std::string, double> seconds;
  bool skipped = false;  ///< non-finite loss or gradient: no step taken
  /// MES of the mesh after this iteration (docs/evaluate.md), when the run
  /// has a scoring model and the iteration is a render_every one; else NaN.
  double score = std::numeric_limits<double>::quiet_NaN();
  /// One line for the user about this iteration ("" = none): a remesh
  /// budget capped to the memory the process has, a pass skipped.
  std::string notice;
};

/// A change made to a live run (a field or the guidance), in force from
/// iteration after_iteration + 1 on: what a replay of the run needs.
struct RunEvent {
  int64_t after_iteration = 0;
  std::string field;  ///< dotted config field, or "guidance"
  std::string value;  ///< the field's JSON value, or the new guidance's description
};

/// An append-only sequence of IterationLog. Copies share storage: a copy is
/// a pointer and a length, and sees exactly the entries that existed when it
/// was made. push_back never moves or changes an entry; after a copy was
/// made, only one of the two may keep appending without a private copy
/// (a push_back on the other one clones the shared prefix first). Reading
/// is thread-safe; appending is for one thread at a time.
class IterationHistory {
 public:
  IterationHistory() = default;
  // Implicit: a parsed log (a vector) reads as a history.
  IterationHistory(const std::vector<IterationLog>& logs);  // NOLINT(google-explicit-constructor)

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const IterationLog& operator[](std::size_t i) const;
  const IterationLog& back() const { return (*this)[size_ - 1]; }
  void push_back(IterationLog log);
  std::vector<IterationLog> to_vector() const;

  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = IterationLog;
    using difference_type = std::ptrdiff_t;
    using pointer = const IterationLog*;
    using reference = const IterationLog&;
    const_iterator(const IterationHistory* h, std::size_t i) : h_(h), i_(i) {}
    reference operator*() const { return (*h_)[i_]; }
    pointer operator->() const { return &(*h_)[i_]; }
    const_iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator==(const const_iterator& o) const { return i_ == o.i_; }
    bool operator!=(const const_iterator& o) const { return i_ != o.i_; }

   private:
    const IterationHistory* h_;
    std::size_t i_;
  };
  const_iterator begin() const { return {this, 0}; }
  const_iterator end() const { return {this, size_}; }

 private:
  // Chunk k holds kFirstChunk << k entries, so 40 chunks never fill and no
  // chunk is ever reallocated.
  static constexpr std::size_t kFirstChunk = 64;
  struct Store {
    std::array<std::unique_ptr<IterationLog[]>, 40> chunks;
    std::size_t length = 0;  // entries written, by whichever copy appended last
  };
  IterationLog& slot(std::size_t i) const;
  std::shared_ptr<Store> store_;
  std::size_t size_ = 0;
};

}  // namespace r3m
