// SIMD kernels over GCC vector types, included by kernels.cpp once per ISA,
// each time inside its own anonymous namespace with a `#pragma GCC target` in
// effect and V (float vector), VI (int vector of the same lanes), kLanes and
// kRows (rows per register tile) defined. Everything here has internal linkage
// and calls no library function, so no code compiled for one ISA can be
// picked by the linker for another.

[[gnu::always_inline]] inline V load(const float* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}

[[gnu::always_inline]] inline void store(float* p, V v) { __builtin_memcpy(p, &v, sizeof v); }

[[gnu::always_inline]] inline float lane_max(V v) {
  float m = v[0];
  for (int i = 1; i < kLanes; ++i) m = v[i] > m ? v[i] : m;
  return m;
}

[[gnu::always_inline]] inline float lane_sum(V v) {
  float s = 0.F;
  for (int i = 0; i < kLanes; ++i) s += v[i];
  return s;
}

/// exp(x), Cephes' single-precision polynomial (as Eigen's pexp): inputs are
/// clamped to [-87.3, 88.4] (exp(-87.3) ~ 1e-38 stands in for 0).
[[gnu::always_inline]] inline V vexp(V x) {
  const V lo = V{} - 87.3F;
  const V hi = V{} + 88.3762626647949F;
  x = x < lo ? lo : x;
  x = x > hi ? hi : x;
  V fx = x * 1.44269504088896341F;
  fx = (fx + 12582912.F) - 12582912.F;  // round to nearest
  x = x - fx * 0.693359375F;
  x = x + fx * 2.12194440e-4F;
  const V z = x * x;
  V y = V{} + 1.9875691500e-4F;
  y = y * x + 1.3981999507e-3F;
  y = y * x + 8.3334519073e-3F;
  y = y * x + 4.1665795894e-2F;
  y = y * x + 1.6666665459e-1F;
  y = y * x + 5.0000001201e-1F;
  y = y * z + x + 1.F;
  VI n = __builtin_convertvector(fx, VI);
  n = (n + 127) << 23;
  V pow2n;
  __builtin_memcpy(&pow2n, &n, sizeof pow2n);
  return y * pow2n;
}

/// One register tile: c[R, 2 * kLanes] = a[R, k] * b[k, 2 * kLanes] (+ bias).
template <int R>
[[gnu::always_inline]] inline void tile(Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
                                        Index ldc, const float* bias) {
  V acc0[R], acc1[R];
  for (int i = 0; i < R; ++i) {
    acc0[i] = bias != nullptr ? load(bias) : V{};
    acc1[i] = bias != nullptr ? load(bias + kLanes) : V{};
  }
  for (Index p = 0; p < k; ++p) {
    const V b0 = load(b + p * ldb);
    const V b1 = load(b + p * ldb + kLanes);
    for (int i = 0; i < R; ++i) {
      const float s = a[i * lda + p];
      acc0[i] += s * b0;
      acc1[i] += s * b1;
    }
  }
  for (int i = 0; i < R; ++i) {
    store(c + i * ldc, acc0[i]);
    store(c + i * ldc + kLanes, acc1[i]);
  }
}

/// One vector of columns: c[R, kLanes] = a[R, k] * b[k, kLanes] (+ bias), for what is left of the
/// two-vector tiles (a 16-column layer on AVX-512 computes 16 columns, not 32).
template <int R>
[[gnu::always_inline]] inline void tile1(Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
                                         Index ldc, const float* bias) {
  V acc[R];
  for (int i = 0; i < R; ++i) acc[i] = bias != nullptr ? load(bias) : V{};
  for (Index p = 0; p < k; ++p) {
    const V b0 = load(b + p * ldb);
    for (int i = 0; i < R; ++i) acc[i] += a[i * lda + p] * b0;
  }
  for (int i = 0; i < R; ++i) store(c + i * ldc, acc[i]);
}

/// Columns left of a register tile: plain loops.
void tail(Index rows, Index cols, Index k, const float* a, Index lda, const float* b, Index ldb, float* c, Index ldc,
          const float* bias) {
  for (Index i = 0; i < rows; ++i) {
    for (Index j = 0; j < cols; ++j) {
      float s = bias != nullptr ? bias[j] : 0.F;
      for (Index p = 0; p < k; ++p) s += a[i * lda + p] * b[p * ldb + j];
      c[i * ldc + j] = s;
    }
  }
}

template <int R>
void row_block(Index n_main, Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
               Index ldc, const float* bias) {
  for (Index j = 0; j < n_main; j += 2 * kLanes) {
    tile<R>(k, a, lda, b + j, ldb, c + j, ldc, bias != nullptr ? bias + j : nullptr);
  }
  Index j = n_main;
  if (n - j >= kLanes) {
    tile1<R>(k, a, lda, b + j, ldb, c + j, ldc, bias != nullptr ? bias + j : nullptr);
    j += kLanes;
  }
  if (j < n) tail(R, n - j, k, a, lda, b + j, ldb, c + j, ldc, bias != nullptr ? bias + j : nullptr);
}

template <int R>
void row_block_upto(int rows, Index n_main, Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
                    float* c, Index ldc, const float* bias) {
  if constexpr (R > 0) {
    if (rows == R) {
      row_block<R>(n_main, n, k, a, lda, b, ldb, c, ldc, bias);
    } else {
      row_block_upto<R - 1>(rows, n_main, n, k, a, lda, b, ldb, c, ldc, bias);
    }
  }
}

void gemm(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c, Index ldc,
          const float* bias) {
  const Index n_main = n - n % (2 * kLanes);
  Index i = 0;
  for (; i + kRows <= m; i += kRows) row_block<kRows>(n_main, n, k, a + i * lda, lda, b, ldb, c + i * ldc, ldc, bias);
  if (i < m) {
    row_block_upto<kRows - 1>(static_cast<int>(m - i), n_main, n, k, a + i * lda, lda, b, ldb, c + i * ldc, ldc, bias);
  }
}

void exp_rows(float* x, Index rows, Index cols, Index ld, float scale, float* sums) {
  const Index main = cols - cols % kLanes;
  for (Index r = 0; r < rows; ++r) {
    float* row = x + r * ld;
    V vmax = V{} + row[0];
    for (Index j = 0; j < main; j += kLanes) {
      const V v = load(row + j);
      vmax = v > vmax ? v : vmax;
    }
    float mx = lane_max(vmax);
    for (Index j = main; j < cols; ++j) mx = row[j] > mx ? row[j] : mx;
    const float offset = mx * scale;
    V vsum{};
    for (Index j = 0; j < main; j += kLanes) {
      const V e = vexp(load(row + j) * scale - offset);
      store(row + j, e);
      vsum += e;
    }
    float sum = lane_sum(vsum);
    if (main < cols) {  // the last partial vector through a padded copy
      float pad[kLanes];
      for (int j = 0; j < kLanes; ++j) pad[j] = main + j < cols ? row[main + j] * scale - offset : -100.F;
      const V e = vexp(load(pad));
      for (Index j = main; j < cols; ++j) {
        row[j] = e[j - main];
        sum += e[j - main];
      }
    }
    sums[r] = sum;
  }
}

/// erf(x), the rational approximation of Eigen's generic_fast_erf_float.
[[gnu::always_inline]] inline V verf(V x) {
  x = x > 4.F ? V{} + 4.F : x;
  x = x < -4.F ? V{} - 4.F : x;
  const V x2 = x * x;
  V p = x2 * -2.72614225801306e-10F + 2.77068142495902e-08F;
  p = x2 * p + -2.10102402082508e-06F;
  p = x2 * p + -5.69250639462346e-05F;
  p = x2 * p + -7.34990630326855e-04F;
  p = x2 * p + -2.95459980854025e-03F;
  p = x2 * p + -1.60960333262415e-02F;
  p = x * p;
  V q = x2 * -1.45660718464996e-05F + -2.13374055278905e-04F;
  q = x2 * q + -1.68282697438203e-03F;
  q = x2 * q + -7.37332916720468e-03F;
  q = x2 * q + -1.42647390514189e-02F;
  return p / q;
}

void gelu_rows(float* x, Index rows, Index cols, Index ld) {
  const float inv_sqrt2 = 0.70710678118654752F;
  for (Index r = 0; r < rows; ++r) {
    float* row = x + r * ld;
    Index j = 0;
    for (; j + kLanes <= cols; j += kLanes) {
      const V v = load(row + j);
      store(row + j, 0.5F * v * (1.F + verf(v * inv_sqrt2)));
    }
    if (j < cols) {
      float pad[kLanes] = {};
      for (Index t = j; t < cols; ++t) pad[t - j] = row[t];
      const V v = load(pad);
      const V g = 0.5F * v * (1.F + verf(v * inv_sqrt2));
      for (Index t = j; t < cols; ++t) row[t] = g[t - j];
    }
  }
}

void row_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum) {
  const Index main = cols - cols % kLanes;
  for (Index r = 0; r < rows; ++r) {
    const float* row = x + r * ld;
    V vmax = V{} + row[0];
    for (Index j = 0; j < main; j += kLanes) {
      const V v = load(row + j);
      vmax = v > vmax ? v : vmax;
    }
    float mx = lane_max(vmax);
    for (Index j = main; j < cols; ++j) mx = row[j] > mx ? row[j] : mx;
    V vsum{};
    for (Index j = 0; j < main; j += kLanes) vsum += vexp(load(row + j) - mx);
    float s = lane_sum(vsum);
    if (main < cols) {
      float pad[kLanes];
      for (int j = 0; j < kLanes; ++j) pad[j] = main + j < cols ? row[main + j] - mx : -100.F;
      const V e = vexp(load(pad));
      for (Index j = main; j < cols; ++j) s += e[j - main];
    }
    max[r] = mx;
    sum[r] = s;
  }
}

void col_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum) {
  const Index main = cols - cols % kLanes;
  for (Index j = 0; j < cols; ++j) {
    max[j] = x[j];
    sum[j] = 0.F;
  }
  for (Index r = 1; r < rows; ++r) {
    const float* row = x + r * ld;
    for (Index j = 0; j < main; j += kLanes) {
      const V v = load(row + j);
      const V m = load(max + j);
      store(max + j, v > m ? v : m);
    }
    for (Index j = main; j < cols; ++j) max[j] = row[j] > max[j] ? row[j] : max[j];
  }
  for (Index r = 0; r < rows; ++r) {
    const float* row = x + r * ld;
    for (Index j = 0; j < main; j += kLanes) store(sum + j, load(sum + j) + vexp(load(row + j) - load(max + j)));
    if (main < cols) {
      float pad[kLanes];
      for (int j = 0; j < kLanes; ++j) pad[j] = main + j < cols ? row[main + j] - max[main + j] : -100.F;
      const V e = vexp(load(pad));
      for (Index j = main; j < cols; ++j) sum[j] += e[j - main];
    }
  }
}
