// LightGlue's log-assignment head (MatchAssignment + sigmoid_log_double_softmax)
// and the mapping of the filtered matches back to the original points.
#include <cmath>

#include <hylivo/glue/lightglue.hpp>

#include <hylivo/features/kernels.hpp>

namespace hylivo::glue {

namespace {

constexpr Eigen::Index kPad = 32;  // keys of the similarity GEMM padded to whole register tiles

// lse(row) for every row of s.
void logsumexp_rows(const CRef& s, Eigen::Map<Eigen::VectorXf> out, Eigen::Map<Eigen::VectorXf> max) {
  parallel_chunks(s.rows(), 64, [&](Eigen::Index begin, Eigen::Index end) {
    kernels::row_max_sumexp(s.data() + begin * s.outerStride(), end - begin, s.cols(), s.outerStride(),
                            max.data() + begin, out.data() + begin);
    for (Eigen::Index r = begin; r < end; ++r) out(r) = max(r) + std::log(out(r));
  });
}

// lse(column) for every column of s, in fixed column blocks.
void logsumexp_cols(const CRef& s, Eigen::Map<Eigen::VectorXf> out, Eigen::Map<Eigen::VectorXf> max) {
  parallel_chunks(s.cols(), 256, [&](Eigen::Index begin, Eigen::Index end) {
    kernels::col_max_sumexp(s.data() + begin, s.rows(), end - begin, s.outerStride(), max.data() + begin,
                            out.data() + begin);
    for (Eigen::Index j = begin; j < end; ++j) out(j) = max(j) + std::log(out(j));
  });
}

}  // namespace

void LightGlue::assign(const AssignmentWeights& head) {
  Image& i0 = images_[0];
  Image& i1 = images_[1];
  const int d = weights_.dim;
  const float scale = 1.F / std::pow(static_cast<float>(d), 0.25F);
  MapRM md0 = i0.projected.view(i0.count, d);
  MapRM md1 = i1.projected.view(i1.count, d);
  linear(head.final_proj, i0.x.view(i0.count, d), md0);
  linear(head.final_proj, i1.x.view(i1.count, d), md1);
  md0 *= scale;
  md1 *= scale;
  const Eigen::Index m = i0.count;
  const Eigen::Index n = i1.count;
  const Eigen::Index n_pad = (n + kPad - 1) / kPad * kPad;
  MapRM md1_t = keys_t_.view(d, n_pad);
  md1_t.leftCols(n) = md1.transpose();
  md1_t.rightCols(n_pad - n).setZero();
  MapRM sim_padded = similarity_.view(m, n_pad);
  parallel_chunks(m, 128, [&](Eigen::Index begin, Eigen::Index end) {
    kernels::gemm(end - begin, n_pad, d, md0.data() + begin * d, d, md1_t.data(), n_pad,
                  sim_padded.data() + begin * n_pad, n_pad, nullptr);
  });
  const auto sim = sim_padded.leftCols(n);
  auto z0 = z0_.vec(m);
  auto z1 = z1_.vec(n);
  auto lse_rows = lse_rows_.vec(m);
  auto lse_cols = lse_cols_.vec(n);
  const MapRM x0 = i0.x.view(m, d);
  const MapRM x1 = i1.x.view(n, d);
  for (Eigen::Index r = 0; r < m; ++r) z0(r) = x0.row(r).dot(head.matchability.weight.row(0)) + head.matchability.bias(0);
  for (Eigen::Index r = 0; r < n; ++r) z1(r) = x1.row(r).dot(head.matchability.weight.row(0)) + head.matchability.bias(0);
  logsumexp_rows(sim, lse_rows, row_max_.vec(m));
  logsumexp_cols(sim, lse_cols, col_max_.vec(n));
  // Per-column constant: logsigmoid(z1_j) - lse_col_j; per row: logsigmoid(z0_i) - lse_row_i.
  for (Eigen::Index j = 0; j < n; ++j) lse_cols(j) = log_sigmoid(z1(j)) - lse_cols(j);
  MapRM la = la_.view(m + 1, n + 1);
  parallel_chunks(m, 64, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index r = begin; r < end; ++r) {
      const float row_term = log_sigmoid(z0(r)) - lse_rows(r);
      la.row(r).head(n) = (2.F * sim.row(r).array()) + lse_cols.transpose().array() + row_term;
      la(r, n) = log_sigmoid(-z0(r));
    }
  });
  for (Eigen::Index j = 0; j < n; ++j) la(m, j) = log_sigmoid(-z1(j));
  la(m, n) = 0.F;
  la_data_ = la.data();
  la_rows_ = m + 1;
  la_cols_ = n + 1;
}

void LightGlue::finish(const AssignmentWeights& head, bool pruning, int executed, Eigen::Index m, Eigen::Index n,
                       MatchResult& result) {
  const auto um = static_cast<std::size_t>(m);
  const auto un = static_cast<std::size_t>(n);
  result.matches0.assign(um, -1);
  result.matches1.assign(un, -1);
  result.scores0.assign(um, 0.F);
  result.scores1.assign(un, 0.F);
  result.layers_run = executed;
  const Image& i0 = images_[0];
  const Image& i1 = images_[1];
  result.kept0.assign(i0.index.begin(), i0.index.end());
  result.kept1.assign(i1.index.begin(), i1.index.end());
  const int n_layers = static_cast<int>(weights_.layers.size());
  if (pruning) {
    result.prune0.assign(i0.prune.begin(), i0.prune.end());
    result.prune1.assign(i1.prune.begin(), i1.prune.end());
  } else {
    result.prune0.assign(um, n_layers);
    result.prune1.assign(un, n_layers);
  }
  if (i0.count == 0 || i1.count == 0) {
    la_data_ = nullptr;
    la_rows_ = la_cols_ = 0;
    return;
  }
  assign(head);
  filter_.run(log_assignment().topLeftCorner(i0.count, i1.count), options_.filter_threshold);
  for (Eigen::Index r = 0; r < i0.count; ++r) {
    const int original = i0.index[static_cast<std::size_t>(r)];
    const int partner = filter_.matches0[static_cast<std::size_t>(r)];
    result.matches0[static_cast<std::size_t>(original)] = partner < 0 ? -1 : i1.index[static_cast<std::size_t>(partner)];
    result.scores0[static_cast<std::size_t>(original)] = filter_.scores0[static_cast<std::size_t>(r)];
  }
  for (Eigen::Index c = 0; c < i1.count; ++c) {
    const int original = i1.index[static_cast<std::size_t>(c)];
    const int partner = filter_.matches1[static_cast<std::size_t>(c)];
    result.matches1[static_cast<std::size_t>(original)] = partner < 0 ? -1 : i0.index[static_cast<std::size_t>(partner)];
    result.scores1[static_cast<std::size_t>(original)] = filter_.scores1[static_cast<std::size_t>(c)];
  }
}

std::size_t LightGlue::workspace_bytes() const {
  std::size_t total = qkv_.capacity_bytes() + similarity_.capacity_bytes() + la_.capacity_bytes() +
                      attention_.capacity_bytes() + keys_t_.capacity_bytes();
  for (const Image& img : images_) {
    for (const Buffer* b : {&img.x, &img.cos, &img.sin, &img.a, &img.v, &img.context, &img.cat, &img.hidden,
                            &img.projected, &img.token}) {
      total += b->capacity_bytes();
    }
  }
  return total;
}

}  // namespace hylivo::glue
