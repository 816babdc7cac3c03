#pragma once
// Implementation of hylivo::glue::parallel_chunks (included by nn.hpp).
#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

namespace hylivo::glue {

template <class Fn>
void parallel_chunks(Eigen::Index n, Eigen::Index chunk, const Fn& fn) {
  if (n <= 0) return;
  const Eigen::Index count = (n + chunk - 1) / chunk;
  if (count == 1) {
    fn(Eigen::Index{0}, n);
    return;
  }
  tbb::parallel_for(
      tbb::blocked_range<Eigen::Index>(0, count, 1),
      [&](const tbb::blocked_range<Eigen::Index>& r) {
        for (Eigen::Index c = r.begin(); c != r.end(); ++c) {
          const Eigen::Index begin = c * chunk;
          fn(begin, std::min(n, begin + chunk));
        }
      },
      tbb::simple_partitioner());
}

}  // namespace hylivo::glue
