// The traversal kernel (included three times by traversal.cpp, once per instruction set, inside a
// namespace of its own; LOGPSM_HW_LANES is the chunk width). See traversal.cpp for the math.
// NOLINT(build/header_guard): deliberately no include guard.
// GCC/Clang vector extensions: portable SIMD, kLanes lanes per chunk (LOGPSM_HW_LANES: 8 for
// the AVX2 and AVX-512 copies, 4 for the baseline SSE2 copy, whose registers hold 4 int32); the
// AVX-512 copy (LOGPSM_HW_AVX512_ROW) steps its rows 16 lanes at a time (row_avx512).
constexpr int kLanes = LOGPSM_HW_LANES;
using I32x8 = int32_t __attribute__((vector_size(4 * kLanes)));
using U32x8 = uint32_t __attribute__((vector_size(4 * kLanes)));
using I64x8 = int64_t __attribute__((vector_size(8 * kLanes)));
using U64x8 = uint64_t __attribute__((vector_size(8 * kLanes)));

// Walks one triangle through one bin. kInstrumented adds coverage counting and the tracing of
// trace.h (writer ids, tile accesses), each when its buffer is given; kCounted walks the
// classified hierarchy and keeps its counters (per-level classes, texels tested); kTexelCounts
// keeps the texels covered and passed, which the functional walk counts too when the hierarchy's
// counters come from its corner tests alone (traversal_events.h). The plain instantiations
// compile the rest away.
template <bool kInstrumented, bool kCounted, bool kTexelCounts = kCounted>
class TriangleWalker {
 public:
  TriangleWalker(const MapLayout& layout, const int64_t* rows, const TraversalTarget& target,
                 TraversalCounts& counts, TraversalScratch& scratch,
                 std::vector<uint32_t>* accesses, int bin_col0, int bin_col1, int bin_row0)
      : layout_(layout),
        rows_(rows),
        target_(target),
        counts_(counts),
        scratch_(scratch),
        accesses_(accesses),
        format_(uint32_t(target.depth_max)),
        biased_(target.bias.enabled()),
        bin_col0_(bin_col0),
        bin_col1_(bin_col1),
        bin_row0_(bin_row0) {
    for (int k = 0; k < kLanes; ++k) lane_[k] = k;
  }

  void walk(const SetupTriangle& tri, uint32_t writer, Rect bin_rect) {
    if constexpr (kTexelCounts) {
      covered_acc_ = I32x8{};
      passed_acc_ = I32x8{};
    }
    walk_rect(tri, writer, bin_rect);
    if constexpr (kTexelCounts) {
      counts_.texels_covered += uint64_t(-reduce(covered_acc_));
      counts_.depth_passed += uint64_t(-reduce(passed_acc_));
    }
  }

 private:
  void walk_rect(const SetupTriangle& tri, uint32_t writer, Rect bin_rect) {
    tri_ = &tri;
    steps32_ = steps32(tri, target_.model_tile_size);
    writer_ = writer;
    ++walk_id_;
    if (walk_id_ == 0) {  // wrapped: forget every row stamp
      std::fill(std::begin(row_stamp_), std::end(row_stamp_), 0u);
      walk_id_ = 1;
    }
    // Per-lane steps of this triangle, once per walk: dZi lane (64-bit, modulo 2^64) and A_k lane
    // (32-bit when the budget holds; the functional path tests edges per row, not per lane).
#ifdef LOGPSM_HW_AVX512_ROW
    // One multiply for the eight lanes; the 8-lane and AVX2 steps are the same values.
    z16_lo_ = _mm512_mullo_epi64(_mm512_set1_epi64(tri.depth.dZi), lanes64_);
    z16_hi_ = _mm512_add_epi64(z16_lo_, _mm512_set1_epi64(int64_t(uint64_t(tri.depth.dZi) * 8)));
    z16_chunk_ = _mm512_set1_epi64(int64_t(uint64_t(tri.depth.dZi) * 16));
    zstep_ = I64x8(z16_lo_);
#else
    for (int k = 0; k < kLanes; ++k) zstep_[k] = int64_t(uint64_t(tri.depth.dZi) * uint64_t(k));
#endif
    for (int k = 0; k < 3; ++k) row_offset_[k] = tri.A[k] * layout_.s_half + tri.C[k];
#ifdef LOGPSM_HW_AVX512_ROW
    // The AVX-512 copy's functional walk sets up only what its rows use (no AVX2 lanes, no row
    // stamps), except for rectangles inside one 4x4 sub-block (the AVX2 4x4 kernel, below). Its
    // row kernels do not count texels: a functional walk that does takes the AVX2 paths.
    if constexpr (!kCounted && !kTexelCounts) {
      if (functional_walk_avx512(bin_rect)) return;
    }
#endif
#ifdef LOGPSM_HW_AVX2_ROW
    z_step_lo_ = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&zstep_));
    z_step_hi_ = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&zstep_) + 1);
    z_chunk_ = _mm256_set1_epi64x(int64_t(uint64_t(tri.depth.dZi) * kLanes));
    depth_in_range_ = plane_within_format(bin_rect);
#endif
    const int width = bin_rect.c1 - bin_rect.c0 + 1, height = bin_rect.r1 - bin_rect.r0 + 1;
    if constexpr (!kCounted) {
      // Nothing counts the hierarchy's classes: the functional path gives the same texels and
      // depths without it (tested_per_lane, else the rows' spans).
      if (!tested_per_lane(bin_rect)) {
        prepare_row_spans(tri);
        row_spans(bin_rect);
        return;
      }
    }
    prepare_edge_lanes(tri);
    if (kInstrumented && target_.writer != nullptr) begin_access_stamps();
    if constexpr (!kCounted) {
#if defined(LOGPSM_HW_AVX2_ROW) && !defined(LOGPSM_HW_AVX512_ROW)
      // Each row once, so its terms are computed without the row stamp.
      if (!one_sub_block(bin_rect) && bin_col1_ - bin_col0_ + 1 >= kLanes) {  // else 4x4 kernel
        for (int j = bin_rect.r0; j <= bin_rect.r1; ++j) {
          compute_row(j);
          row_avx2<true>(j, bin_rect.c0, bin_rect.c1);
        }
        return;
      }
#endif
      test_texels(bin_rect);
      return;
    }
    const int sub = layout_.sub_block_size, block = layout_.block_size;
    // Direct paths (rectangles no larger than a block skip the classification above them):
    // a rectangle inside one aligned sub-block is tested at once; one whose width and height are
    // at most a block (aligned or not) is tested row by row, 8 lanes at a time, because a
    // block's rows are two chunks, cheaper than classifying its sub-blocks.
    const int sub_shift = std::countr_zero(unsigned(sub));  // sizes are powers of two
    if (sub < block && bin_rect.c0 >> sub_shift == bin_rect.c1 >> sub_shift &&
        bin_rect.r0 >> sub_shift == bin_rect.r1 >> sub_shift) {
      if constexpr (kCounted) ++counts_.direct_sub_block;
      test_texels(bin_rect);
    } else if (block < layout_.tile_size && width <= block && height <= block) {
      if constexpr (kCounted) ++counts_.direct_block;
      test_texels(bin_rect);
    } else {
      visit(bin_rect, 0);
    }
  }

  // Whether the functional walk tests the rectangle per lane, row by row: at most two chunks wide
  // and a block high (one or two chunks per row cost less than the row's span), in 32-bit lanes,
  // so at most the model's tile wide (traversal.cpp, "32-bit stepping": the functional bins may
  // be larger). Otherwise it walks the rows' spans (row_spans).
  bool tested_per_lane(const Rect& r) const {
    return steps32_ && r.c1 - r.c0 + 1 <= std::min(2 * kLanes, target_.model_tile_size) &&
           r.r1 - r.r0 + 1 <= layout_.block_size;
  }
#ifdef LOGPSM_HW_AVX2_ROW
  // A rectangle for the 4x4 kernel (sub_block_avx2): inside one aligned 4x4 sub-block.
  bool one_sub_block(const Rect& r) const {
    return r.c0 >> 2 == r.c1 >> 2 && r.r1 - r.r0 < layout_.sub_block_size &&
           sub_block_kernel_fits(layout_.sub_block_size, r.c0);
  }
#endif
  void prepare_row_spans(const SetupTriangle& tri) {
    for (int k = 0; k < 3; ++k) inverse_a_[k] = tri.A[k] == 0 ? 0.0 : 1.0 / double(tri.A[k]);
  }
#ifdef LOGPSM_HW_AVX512_ROW
  // The functional walk of the AVX-512 copy; false for a rectangle left to the 4x4 kernel.
  bool functional_walk_avx512(const Rect& r) {
    depth_in_range_ = plane_within_format(r);
    if (!tested_per_lane(r)) {
      prepare_row_spans(*tri_);
      row_spans(r);
      return true;
    }
    if (one_sub_block(r)) return false;
    for (int e = 0; e < 3; ++e) {
      edge16_[e] = _mm512_mullo_epi32(_mm512_set1_epi32(int32_t(tri_->A[e])), lanes32_);
    }
    if (depth_in_range_) {
      edge_rows_avx512<false>(r);
    } else {
      edge_rows_avx512<true>(r);
    }
    return true;
  }
#endif
  // Per-lane edge steps of the walk's triangle: A_k times the lane (32-bit when the budget
  // holds), per chunk and per 4x4 sub-block lane.
  void prepare_edge_lanes(const SetupTriangle& tri) {
#ifdef LOGPSM_HW_AVX2_ROW
    if (steps32_) {
      for (int e = 0; e < 3; ++e) {
        edge_step_[e] = _mm256_set1_epi32(int32_t(tri.A[e] * kLanes));
        quad_step_[e] = _mm256_mullo_epi32(_mm256_set1_epi32(int32_t(tri.A[e])), quad_columns_);
      }
    }
#endif
#ifdef LOGPSM_HW_AVX512_ROW
    if (steps32_) {
      for (int e = 0; e < 3; ++e) {
        edge16_[e] = _mm512_mullo_epi32(_mm512_set1_epi32(int32_t(tri.A[e])), lanes32_);
        edge16_step_[e] = _mm512_set1_epi32(int32_t(tri.A[e] * 16));
      }
    }
#endif
    if (steps32_) {
      for (int e = 0; e < 3; ++e) step32_[e] = int32_t(tri.A[e]) * lane_;
    } else {
      for (int e = 0; e < 3; ++e) {
        for (int k = 0; k < kLanes; ++k) step64_[e][k] = tri.A[e] * k;
      }
    }
  }

  static int64_t reduce(I32x8 v) {
    int64_t sum = 0;
    for (int k = 0; k < kLanes; ++k) sum += v[k];
    return sum;
  }

  // Row terms of row j (r_k(j) of the file comment, and the depth base at col_ref), computed on
  // first use per walk.
  [[gnu::always_inline]] inline void ensure_row(int j) {
    const int slot = j - bin_row0_;
    if (row_stamp_[slot] == walk_id_) return;
    row_stamp_[slot] = walk_id_;
    compute_row(j);
  }
  // The row terms of row j into its slot, unconditionally (without the stamp).
  [[gnu::always_inline]] inline void compute_row(int j) {
    const int slot = j - bin_row0_;
    const SetupTriangle& tri = *tri_;
    const int sb = layout_.subtexel_bits;
    const int64_t P = rows_[j];
    for (int k = 0; k < 3; ++k) row_e_[k][slot] = (tri.B[k] * P + row_offset_[k]) >> sb;
    row_z_[slot] = depth_base(j, P);
  }
  // The depth plane at col_ref of row j (P = rows_[j]), with the polygon offset of the row.
  [[gnu::always_inline]] inline int64_t depth_base(int j, int64_t P) const {
    return with_bias(j, tri_->depth.row_base(P));
  }
  // A row's depth base plus its polygon offset (none without a bias).
  [[gnu::always_inline]] inline int64_t with_bias(int j, int64_t base) const {
    if (!biased_) return base;
    return int64_t(uint64_t(base) +
                   uint64_t(depth_bias(tri_->depth, target_.row_spacing[j], target_.bias)));
  }
  // Corner tests on e (exact, see the file comment): over the rectangle max e_k = A_k c_(A>0 ?
  // hi : lo) + r_k(B > 0 ? hi : lo), min e_k the opposite.
  BlockClass classify(const Rect& r) {
    ensure_row(r.r0);
    ensure_row(r.r1);
    const int s0 = r.r0 - bin_row0_, s1 = r.r1 - bin_row0_;
    bool accept = true;
    for (int k = 0; k < 3; ++k) {
      const int64_t A = tri_->A[k], B = tri_->B[k];
      const int64_t r_hi = B > 0 ? row_e_[k][s1] : row_e_[k][s0];
      const int64_t r_lo = B > 0 ? row_e_[k][s0] : row_e_[k][s1];
      const int64_t e_max = A * (A > 0 ? r.c1 : r.c0) + r_hi;
      if (e_max < 0) return BlockClass::empty;
      const int64_t e_min = A * (A > 0 ? r.c0 : r.c1) + r_lo;
      accept &= e_min >= 0;
    }
    return accept ? BlockClass::full : BlockClass::partial;
  }

  // The functional traversal (counters off): per row of the rectangle, the exact span of covered
  // columns from the three edges (row_span.h), then depth-only chunks over it: exactly the
  // hierarchical walk's covered texels, and with them the same depth tests.
  void row_spans(const Rect& r) {
    const SetupTriangle& tri = *tri_;
    const int sb = layout_.subtexel_bits;
    // Edges that hold over the whole rectangle (corner test, as classify()) bound no row; one that
    // fails at every corner empties it.
    int active[3], n_active = 0;
    const int64_t P0 = rows_[r.r0], P1 = rows_[r.r1];
    for (int k = 0; k < 3; ++k) {
      const int64_t A = tri.A[k], B = tri.B[k];
      const int64_t e0 = (B * P0 + row_offset_[k]) >> sb, e1 = (B * P1 + row_offset_[k]) >> sb;
      const int64_t r_hi = B > 0 ? e1 : e0, r_lo = B > 0 ? e0 : e1;
      if (A * (A > 0 ? r.c1 : r.c0) + r_hi < 0) return;
      if (A * (A > 0 ? r.c0 : r.c1) + r_lo < 0) active[n_active++] = k;
    }
    // Rows where an edge misses the rectangle's columns altogether (its largest value over them,
    // A_k c + r_k(j) at c = c1 or c0, is negative) hold no texel. That value is monotonic in j
    // (r_k is, the row table is increasing), so each edge's rows are found by bisection: thin
    // triangles crossing a bin diagonally leave most of its rows out. An edge along the rows
    // (A = 0) bounds only rows, so after its bisection it drops out of the row loop.
    int j0 = r.r0, j1 = r.r1;
    // Only a bin that cuts the triangle's columns leaves rows without texels inside the
    // rectangle: with all its columns, every row of the texel box crosses the triangle, so no
    // edge misses a row's columns (but for a row between two texel centres, empty anyway). The
    // bisection would then find nothing, and its branches mispredict (50-texel legs in bins as
    // wide as the map: 5-9% of their time).
    const bool columns_clipped = r.c0 != tri.col0 || r.c1 != tri.col1;
    RowSpanEdges edges;
    for (int a = 0; a < n_active; ++a) {
      const int k = active[a];
      const int64_t A = tri.A[k], B = tri.B[k];
      if (A > 0) edges.left[edges.n_left++] = {A, B, row_offset_[k], inverse_a_[k]};
      if (A < 0) edges.right[edges.n_right++] = {A, B, row_offset_[k], inverse_a_[k]};
      if (B == 0 || (A != 0 && (j1 - j0 < kBisectRows || !columns_clipped))) continue;
      const int64_t a_c = A * (A > 0 ? r.c1 : r.c0);
      const auto reaches = [&](int j) {
        return ((B * rows_[j] + row_offset_[k]) >> sb) + a_c >= 0;
      };
      int lo = j0, hi = j1;
      if (B > 0) {  // false, then true: the first row that reaches
        while (lo < hi) {
          const int mid = lo + (hi - lo) / 2;
          if (reaches(mid))
            hi = mid;
          else
            lo = mid + 1;
        }
        j0 = lo;
      } else {  // true, then false: the last row that reaches
        while (lo < hi) {
          const int mid = hi - (hi - lo) / 2;
          if (reaches(mid))
            lo = mid;
          else
            hi = mid - 1;
        }
        j1 = lo;
      }
      if (j0 > j1) return;
    }
#ifdef LOGPSM_HW_AVX512_ROW
    // Eight rows at a time (row_span.h, covered_columns8: no range conditions).
    if constexpr (!kTexelCounts) {
      if (j1 - j0 >= 3) {
        if (depth_in_range_) {
          span_rows_avx512<false>(edges, r, j0, j1);
        } else {
          span_rows_avx512<true>(edges, r, j0, j1);
        }
        return;
      }
    }
#endif
#if defined(LOGPSM_HW_AVX2_ROW)
    // Four rows at a time when the lanes' ranges hold (row_span.h, covered_columns4).
    const RowSpanLanes lanes =
        j1 - j0 >= 3 ? covered_columns4_fits(edges, rows_[j0], rows_[j1], sb, r.c0, r.c1)
                     : RowSpanLanes::none;
    if (lanes == RowSpanLanes::narrow) {
      spans_by_four<false>(edges, r, j0, j1);
      return;
    }
    if (lanes == RowSpanLanes::wide) {
      spans_by_four<true>(edges, r, j0, j1);
      return;
    }
#endif
    for (int j = j0; j <= j1; ++j) {
      int64_t lo, hi;
      covered_columns(edges, rows_[j], sb, r.c0, r.c1, lo, hi);
      span_row(j, lo, hi);
    }
  }
#ifdef LOGPSM_HW_AVX512_ROW
  // The depth unit's constants for depth_chunk16, copied into a local by each row kernel: a
  // local cannot alias the map, so the stores between chunks need not reload them (the walker's
  // own members might be written through the uint32_t stores, as far as the compiler knows).
  struct Chunk16Constants {
    int guard;
    int64_t z_max, half;
    __m512i narrow;  // the even dwords of two eight-lane halves
  };
  Chunk16Constants chunk16_constants() const {
    return {format_.guard_bits, format_.z_max, format_.half, even_dwords16_};
  }
  // One 16-lane chunk of the depth unit at p: the depths (two halves of eight 64-bit lanes,
  // modulo 2^64; the rounding half already added unless kClamp), clamped to [0, Zmax] and rounded
  // when kClamp, narrowed to the stored values (0 <= z + half < 2^63 at covered lanes: the
  // logical shift leaves the value in the low dword), tested LESS against the map and stored
  // where they pass. Lanes outside `mask` are neither read nor written (masked memory operations
  // neither fault nor write there). Returns the lanes that passed.
  template <bool kClamp>
  [[gnu::always_inline]] static inline __mmask16 depth_chunk16(uint32_t* p, __mmask16 mask,
                                                               __m512i z_lo, __m512i z_hi,
                                                               const Chunk16Constants& c) {
    // The clamp and the shift in vector extensions (vpmaxsq, vpminsq, vpsrlq): GCC 12's
    // intrinsics for them read an undefined register and warn (-Wmaybe-uninitialized).
    I64x8 zl = I64x8(z_lo), zh = I64x8(z_hi);
    if constexpr (kClamp) {
      zl = zl < 0 ? I64x8{} : zl;
      zh = zh < 0 ? I64x8{} : zh;
      zl = (zl > c.z_max ? I64x8{} + c.z_max : zl) + c.half;
      zh = (zh > c.z_max ? I64x8{} + c.z_max : zh) + c.half;
    }
    const __m512i q = _mm512_permutex2var_epi32(__m512i(U64x8(zl) >> c.guard), c.narrow,
                                                __m512i(U64x8(zh) >> c.guard));
    const __m512i old = _mm512_maskz_loadu_epi32(mask, p);
    const __mmask16 pass = _mm512_mask_cmplt_epu32_mask(mask, q, old);
    _mm512_mask_storeu_epi32(p, pass, q);
    return pass;
  }
#endif
#ifdef LOGPSM_HW_AVX512_ROW
  // The depth-only rows j0..j1 of row_spans in AVX-512, eight rows at a time: their spans
  // (covered_columns8), depth bases (row_bases8, depth_lanes.h) and the depth at each first
  // covered column in 64-bit lanes, then per row the 16-lane chunks of row_avx512 over the span
  // (the same integers; the last chunk's lanes beyond the span masked).
  // The plane's terms are locals, so the stores to the map need not reload them. kClamp: the
  // plane may leave [0, Zmax] in the rectangle (plane_within_format false).
  template <bool kClamp>
  void span_rows_avx512(const RowSpanEdges& edges, const Rect& r, int j0, int j1) {
    using I64 = int64_t __attribute__((vector_size(64)));
    const DepthPlane plane = tri_->depth;
    const int64_t col_ref = plane.col_ref, dZi = plane.dZi;
    const Chunk16Constants constants = chunk16_constants();
    const int sb = layout_.subtexel_bits;
    const size_t width = size_t(layout_.width);
    const __m512i z_lo_lanes = z16_lo_, z_hi_lanes = z16_hi_, z_chunk = z16_chunk_;
    // The terms of eight rows. Those of the next eight are computed before the chunks of these:
    // their chain of multiplies and conversions (~80 cycles) then overlaps the chunks instead
    // of holding up the next rows' first loads.
    struct Terms {
      alignas(64) int64_t lo[8], hi[8], z_first[8];
    };
    Terms terms[2];
    const auto compute_terms = [&](int j, Terms& t) {
      const int64_t* P = rows_ + j;  // past j1: later rows or the padding (traversal.h)
      covered_columns8(edges, P, sb, r.c0, r.c1, t.lo, t.hi);
      row_bases8(plane, P, t.z_first);
      if (biased_) {
        const int rows = std::min(8, j1 - j + 1);
        for (int k = 0; k < rows; ++k) t.z_first[k] = with_bias(j + k, t.z_first[k]);
      }
      // Without the clamp the quantizer's rounding half joins the base (as in row_avx512); modulo
      // 2^64 (unsigned lanes), as the scalar.
      using U64 = uint64_t __attribute__((vector_size(64)));
      const U64 first = U64(_mm512_load_si512(t.z_first)) +
                        U64(I64(_mm512_load_si512(t.lo)) - col_ref) * uint64_t(dZi) +
                        uint64_t(kClamp ? 0 : constants.half);
      _mm512_store_si512(t.z_first, __m512i(first));
    };
    uint32_t* row = target_.depth + size_t(j0) * width;
    compute_terms(j0, terms[0]);
    for (int j = j0, current = 0; j <= j1; j += 8, current ^= 1) {
      if (j + 8 <= j1) compute_terms(j + 8, terms[current ^ 1]);
      const int64_t *lo = terms[current].lo, *hi = terms[current].hi,
                    *z_first = terms[current].z_first;
      const int rows = std::min(8, j1 - j + 1);
      for (int k = 0; k < rows; ++k, row += width) {
        int left = int(hi[k] - lo[k] + 1);
        if (left <= 0) continue;
        uint32_t* p = row + lo[k];
        const __m512i base = _mm512_set1_epi64(z_first[k]);
        __m512i z_lo = _mm512_add_epi64(base, z_lo_lanes),
                z_hi = _mm512_add_epi64(base, z_hi_lanes);
        // Whole chunks, then the last one's first `left` lanes (1..16) from a scalar register: a
        // broadcast and a compare per chunk would take two more cycles of the vector shuffle
        // port, which bounds this loop.
        for (; left > 16; left -= 16, p += 16) {
          depth_chunk16<kClamp>(p, 0xFFFF, z_lo, z_hi, constants);
          z_lo = _mm512_add_epi64(z_lo, z_chunk);
          z_hi = _mm512_add_epi64(z_hi, z_chunk);
        }
        depth_chunk16<kClamp>(p, __mmask16(_bzhi_u32(0xFFFFu, unsigned(left))), z_lo, z_hi,
                              constants);
      }
    }
  }
#endif
#ifdef LOGPSM_HW_AVX512_ROW
  // The edge-tested rows of a rectangle at most 16 texels wide (walk's per-lane path): one 16-lane
  // chunk per row, its terms eight rows at a time in 64-bit lanes: r_k(j) (the exact multiply
  // and arithmetic shift), the edge values at the first column saturated to +-(2^30 - 1) as
  // row_avx512 does, the depth bases (row_bases8) and the depth at the first column. Then per row
  // the chunk of row_avx512<true>: the same integers.
  template <bool kClamp>
  void edge_rows_avx512(const Rect& r) {
    using I64 = int64_t __attribute__((vector_size(64)));
    const SetupTriangle& tri = *tri_;
    const DepthPlane plane = tri.depth;
    const Chunk16Constants constants = chunk16_constants();
    const int sb = layout_.subtexel_bits;
    const size_t width = size_t(layout_.width);
    const int64_t A[3] = {tri.A[0], tri.A[1], tri.A[2]}, B[3] = {tri.B[0], tri.B[1], tri.B[2]};
    const int64_t offset[3] = {row_offset_[0], row_offset_[1], row_offset_[2]};
    const __m512i z_lo_lanes = z16_lo_, z_hi_lanes = z16_hi_;
    const __m512i edge_lanes[3] = {edge16_[0], edge16_[1], edge16_[2]};
    const __mmask16 columns = _mm512_cmpgt_epi32_mask(_mm512_set1_epi32(r.c1 - r.c0 + 1), lanes32_);
    const uint64_t z_column = uint64_t(int64_t(r.c0) - plane.col_ref) * uint64_t(plane.dZi) +
                              uint64_t(kClamp ? 0 : constants.half);
    // The terms of eight rows, those of the next eight computed before these rows' chunks (as in
    // span_rows_avx512).
    struct Terms {
      alignas(64) int64_t z_first[8];
      alignas(64) int32_t start[3][16];  // per edge, per row (the first eight lanes)
    };
    Terms terms[2];
    const auto compute_terms = [&](int j, Terms& t) {
      const int64_t* P = rows_ + j;  // past r1: later rows or the padding (traversal.h)
      const I64 rows = I64(_mm512_loadu_si512(P));
      for (int e = 0; e < 3; ++e) {
        const I64 value = ((rows * B[e] + offset[e]) >> sb) + A[e] * r.c0;
        const I64 saturated = value < -kSaturate32  ? I64{} - kSaturate32
                              : value > kSaturate32 ? I64{} + kSaturate32
                                                    : value;
        _mm256_store_si256(reinterpret_cast<__m256i*>(t.start[e]),
                           _mm512_maskz_cvtepi64_epi32(0xFF, __m512i(saturated)));
      }
      row_bases8(plane, P, t.z_first);
      if (biased_) {
        const int rows_here = std::min(8, r.r1 - j + 1);
        for (int k = 0; k < rows_here; ++k) t.z_first[k] = with_bias(j + k, t.z_first[k]);
      }
    };
    uint32_t* row = target_.depth + size_t(r.r0) * width + size_t(r.c0);
    compute_terms(r.r0, terms[0]);
    for (int j = r.r0, current = 0; j <= r.r1; j += 8, current ^= 1) {
      if (j + 8 <= r.r1) compute_terms(j + 8, terms[current ^ 1]);
      const int64_t* z_first = terms[current].z_first;
      const auto& start = terms[current].start;
      const int rows_here = std::min(8, r.r1 - j + 1);
      for (int k = 0; k < rows_here; ++k, row += width) {
        const __m512i any = _mm512_or_si512(
            _mm512_or_si512(_mm512_add_epi32(_mm512_set1_epi32(start[0][k]), edge_lanes[0]),
                            _mm512_add_epi32(_mm512_set1_epi32(start[1][k]), edge_lanes[1])),
            _mm512_add_epi32(_mm512_set1_epi32(start[2][k]), edge_lanes[2]));
        // All three non-negative iff the OR is: its sign bits (vpmovd2m) clear the columns'
        // lanes, off the vector shuffle port a compare would take.
        const __mmask16 mask = _kandn_mask16(_mm512_movepi32_mask(any), columns);
        const __m512i base = _mm512_set1_epi64(int64_t(uint64_t(z_first[k]) + z_column));
        depth_chunk16<kClamp>(row, mask, _mm512_add_epi64(base, z_lo_lanes),
                              _mm512_add_epi64(base, z_hi_lanes), constants);
      }
    }
  }
#endif
#ifdef LOGPSM_HW_AVX2_ROW
  template <bool kWide>
  void spans_by_four(const RowSpanEdges& edges, const Rect& r, int j0, int j1) {
    alignas(32) int64_t P[4], lo[4], hi[4];
    for (int j = j0; j <= j1; j += 4) {
      for (int k = 0; k < 4; ++k) P[k] = rows_[std::min(j + k, j1)];  // past j1: row j1 again
      covered_columns4<kWide>(edges, P, layout_.subtexel_bits, r.c0, r.c1, lo, hi);
      for (int k = 0; k < 4 && j + k <= j1; ++k) span_row(j + k, lo[k], hi[k]);
    }
  }
#endif
  // The depth-only row over a span (none if lo > hi). The row reads its depth base from its slot
  // (no row stamp: each row once per walk).
  [[gnu::always_inline]] inline void span_row(int j, int64_t lo, int64_t hi) {
    if (lo > hi) return;
    row_z_[j - bin_row0_] = depth_base(j, rows_[j]);
    row<false, int32_t>(j, int(lo), int(hi));
  }

  LevelCounts& level_counts(int level) {
    return level == 0 ? counts_.bins : level == 1 ? counts_.blocks : counts_.sub_blocks;
  }
  // Block size of a level; a level whose size equals its parent's is skipped.
  int level_size(int level) const {
    return level == 0   ? layout_.tile_size
           : level == 1 ? layout_.block_size
                        : layout_.sub_block_size;
  }

  void visit(const Rect& r, int level) {
    switch (classify(r)) {
      case BlockClass::empty:
        if constexpr (kCounted) ++level_counts(level).empty;
        return;
      case BlockClass::full:
        if constexpr (kCounted) ++level_counts(level).full;
        fill(r);
        return;
      case BlockClass::partial:
        if constexpr (kCounted) ++level_counts(level).partial;
        descend(r, level + 1);
        return;
    }
  }

  // r is partial at the level above `level`: split it into the blocks of `level` (skipping
  // levels no smaller than their parent), or test texel by texel below the last level.
  void descend(const Rect& r, int level) {
    while (level <= 2 && level_size(level) >= level_size(level - 1)) ++level;
    if (level > 2) {
      test_texels(r);
      return;
    }
    const int size = level_size(level);
    if (level == 2 && size < kLanes) {
      merged_sub_blocks(r, size);
      return;
    }
    // Block indices by shifts, not divisions by the run-time size (~25 cycles each).
    const int shift = std::countr_zero(unsigned(size));
    for (int by = r.r0 >> shift; by <= r.r1 >> shift; ++by) {
      const int r0 = std::max(r.r0, by * size), r1 = std::min(r.r1, by * size + size - 1);
      for (int bx = r.c0 >> shift; bx <= r.c1 >> shift; ++bx) {
        const int c0 = std::max(r.c0, bx * size), c1 = std::min(r.c1, bx * size + size - 1);
        visit(Rect{c0, c1, r0, r1}, level);
      }
    }
  }

  // The last level when its blocks are narrower than a chunk: every sub-block is classified and
  // counted as usual, but consecutive non-empty sub-blocks of a sub-block row are processed as
  // one row segment (tested if any of them is partial, filled otherwise), so a chunk is not
  // half empty. The edge test is exact, so a full sub-block tested with its partial neighbours
  // gives the same texels; the counters are those of the per-sub-block walk.
  void merged_sub_blocks(const Rect& r, int size) {
    // Block indices by shifts, not divisions by the run-time size (~25 cycles each).
    const int shift = std::countr_zero(unsigned(size));
    for (int by = r.r0 >> shift; by <= r.r1 >> shift; ++by) {
      const int r0 = std::max(r.r0, by * size), r1 = std::min(r.r1, by * size + size - 1);
      int run_c0 = -1, run_c1 = -1;
      bool run_partial = false;
      const auto flush = [&] {
        if (run_c0 < 0) return;
        const Rect run{run_c0, run_c1, r0, r1};
#ifdef LOGPSM_HW_AVX2_ROW
        // A run of one sub-block (half a chunk per row): one 4x4 kernel call instead of
        // four half-empty row walks.
        if (run_c0 >> shift == run_c1 >> shift && sub_block_kernel_fits(size, run_c0)) {
          if (run_partial) {
            sub_block_avx2<true>(run);
          } else {
            sub_block_avx2<false>(run);
          }
          run_c0 = -1;
          run_partial = false;
          return;
        }
#endif
        if (run_partial) {
          test_rows(run);
        } else {
          fill(run);
        }
        run_c0 = -1;
        run_partial = false;
      };
      for (int bx = r.c0 >> shift; bx <= r.c1 >> shift; ++bx) {
        const int c0 = std::max(r.c0, bx * size), c1 = std::min(r.c1, bx * size + size - 1);
        const BlockClass k = classify(Rect{c0, c1, r0, r1});
        if constexpr (kCounted) {
          LevelCounts& counts = counts_.sub_blocks;
          if (k == BlockClass::empty) ++counts.empty;
          if (k == BlockClass::full) ++counts.full;
          if (k == BlockClass::partial) {
            ++counts.partial;
            counts_.texels_tested += uint64_t(c1 - c0 + 1) * uint64_t(r1 - r0 + 1);
            if (!steps32_) ++counts_.step64_rects;
          }
        }
        if (k == BlockClass::empty) {
          flush();
          continue;
        }
        if (run_c0 < 0) run_c0 = c0;
        run_c1 = c1;
        run_partial |= k == BlockClass::partial;
      }
      flush();
    }
  }

  // Trivially accepted rectangle: every texel is covered (depth only).
  void fill(const Rect& r) {
    for (int j = r.r0; j <= r.r1; ++j) {
      ensure_row(j);
      row<false, int32_t>(j, r.c0, r.c1);
    }
  }

  void test_texels(const Rect& r) {
    if constexpr (kCounted) {
      counts_.texels_tested += uint64_t(r.c1 - r.c0 + 1) * uint64_t(r.r1 - r.r0 + 1);
      if (!steps32_) ++counts_.step64_rects;
    }
#ifdef LOGPSM_HW_AVX2_ROW
    const int sub = layout_.sub_block_size;
    if (r.c0 >> 2 == r.c1 >> 2 && r.r1 - r.r0 < sub && sub_block_kernel_fits(sub, r.c0)) {
      sub_block_avx2<true>(r);
      return;
    }
#endif
    test_rows(r);
  }
  void test_rows(const Rect& r) {
    if (steps32_) {
      for (int j = r.r0; j <= r.r1; ++j) {
        ensure_row(j);
        row<true, int32_t>(j, r.c0, r.c1);
      }
    } else {
      for (int j = r.r0; j <= r.r1; ++j) {
        ensure_row(j);
        row<true, int64_t>(j, r.c0, r.c1);
      }
    }
  }

  // One row segment [c0, c1] of row j in chunks of 8 lanes inside the bin.
  template <bool kEdges, class Lane>
  [[gnu::always_inline]] inline void row(int j, int c0, int c1) {
#ifdef LOGPSM_HW_AVX512_ROW
    if constexpr (!kInstrumented && (!kEdges || sizeof(Lane) == 4)) {
      row_avx512<kEdges>(j, c0, c1);
      return;
    }
#endif
#ifdef LOGPSM_HW_AVX2_ROW
    if constexpr (!kInstrumented && (!kEdges || sizeof(Lane) == 4)) {
      if (bin_col1_ - bin_col0_ + 1 >= kLanes) {
        row_avx2<kEdges>(j, c0, c1);
        return;
      }
    }
#endif
    const int slot = j - bin_row0_;
    uint32_t* depth_row = target_.depth + size_t(j) * size_t(layout_.width);
    const bool chunks_fit = bin_col1_ - bin_col0_ + 1 >= kLanes;
    for (int b = c0; b <= c1; b += kLanes) {
      // The chunk [start, start + 8) lies in the bin; lanes outside [b, c1] are masked.
      const int start = chunks_fit ? std::min(b, bin_col1_ - kLanes + 1) : b;
      chunk<kEdges, Lane>(j, slot, depth_row, start, b, std::min(c1, b + kLanes - 1), chunks_fit);
    }
  }

  template <bool kEdges, class Lane>
  [[gnu::always_inline]] inline void chunk(int j, int slot, uint32_t* depth_row, int start, int lo,
                                           int hi, bool full_chunk) {
    using LaneVec = std::conditional_t<sizeof(Lane) == 4, I32x8, I64x8>;
    const SetupTriangle& tri = *tri_;
    // Lanes in [lo, hi]: all of them for an interior chunk (no compares), else from the column.
    I32x8 mask;
    if (start == lo && hi == start + kLanes - 1) {
      mask = I32x8{} - 1;
    } else {
      const I32x8 column = lane_ + start;
      mask = (column >= lo) & (column <= hi);
    }
    if constexpr (kEdges) {
      LaneVec any = LaneVec{};
      for (int e = 0; e < 3; ++e) {
        const int64_t start_value = tri.A[e] * start + row_e_[e][slot];
        if constexpr (sizeof(Lane) == 4) {
          any |= int32_t(std::clamp<int64_t>(start_value, -kSaturate32, kSaturate32)) + step32_[e];
        } else {
          any |= start_value + step64_[e];
        }
      }
      // All three non-negative iff the OR has a clear sign bit.
      if constexpr (sizeof(Lane) == 4) {
        mask &= any >= 0;
      } else {
        mask &= __builtin_convertvector(any >= 0, I32x8);
      }
    }
    // Depth plane lanes: z = base + dZi (column - col_ref), modulo 2^64 (depth_plane.h).
    const DepthPlane& plane = tri.depth;
    const uint64_t z_start =
        uint64_t(row_z_[slot]) + uint64_t(int64_t(start) - plane.col_ref) * uint64_t(plane.dZi);
    const I64x8 z = I64x8(z_start + U64x8(zstep_));
    I64x8 zc = z < 0 ? I64x8{} : z;
    zc = zc > format_.z_max ? I64x8{} + format_.z_max : zc;
    // zc >= 0 here, so the shift is logical (AVX2 has no 64-bit arithmetic shift).
    const U32x8 q = __builtin_convertvector(U64x8(zc + format_.half) >> format_.guard_bits, U32x8);
    uint32_t* p = depth_row + start;
    U32x8 old;
    if (full_chunk) {
      std::memcpy(&old, p, sizeof(old));
    } else {
      for (int k = 0; k < kLanes; ++k) old[k] = start + k <= hi ? p[k] : 0u;
    }
    const I32x8 pass = mask & I32x8(q < old);
    const U32x8 merged = pass ? q : old;
    if (full_chunk) {
      std::memcpy(p, &merged, sizeof(merged));
    } else {
      for (int k = 0; k < kLanes; ++k) {
        if (start + k <= hi) p[k] = merged[k];
      }
    }
    if constexpr (kTexelCounts) {
      covered_acc_ += mask;
      passed_acc_ += pass;
    }
    if constexpr (kInstrumented) {
      const size_t row = size_t(j) * size_t(layout_.width);
      if (target_.coverage != nullptr) {
        for (int k = 0; k < kLanes; ++k) {
          if (mask[k] != 0) ++target_.coverage[row + size_t(start + k)];
        }
      }
      if (target_.writer != nullptr) {
        uint32_t lanes = 0;  // bit k: lane k covered
        for (int k = 0; k < kLanes; ++k) {
          lanes |= uint32_t(mask[k] != 0) << k;
          if (pass[k] != 0) target_.writer[row + size_t(start + k)] = writer_;
        }
        // The covered lanes by access tile, in column order: tiles get their records in the
        // order of their first covered texel.
        const int shift = target_.access_tile_shift;
        while (lanes != 0) {
          const int k = std::countr_zero(lanes);
          const int i = start + k;
          const int run = std::min(kLanes - k, (((i >> shift) + 1) << shift) - i);
          const uint32_t run_mask = (uint32_t{1} << run) - 1;  // run <= kLanes < 32
          touch_run(i, j, (lanes >> k) & run_mask);
          lanes &= ~(run_mask << k);
        }
      }
    }
  }

#ifdef LOGPSM_HW_AVX2_ROW
  // True when the depth plane lies in [0, Zmax] over the whole rectangle, so that no covered
  // texel's depth needs the clamp. Without a bias the row base is monotonic in P (a floor of a
  // linear function) and each row is linear in the column, so the four corners bound the plane;
  // with a bias the per-row offset depends on the row spacing, so the clamp stays.
  bool plane_within_format(const Rect& r) {
    if (biased_) return false;
    const DepthPlane& plane = tri_->depth;
    for (const int j : {r.r0, r.r1}) {
      // The counted walk computes these rows' terms anyway (stamped, once per walk); the
      // functional one only needs the two bases.
      int64_t base;
      if constexpr (kCounted) {
        ensure_row(j);
        base = row_z_[j - bin_row0_];  // = row_base: no bias here
      } else {
        base = plane.row_base(rows_[j]);
      }
      for (const int c : {r.c0, r.c1}) {
        const Int128 z = Int128(base) + Int128(c - plane.col_ref) * plane.dZi;
        if (z < 0 || z > Int128(format_.z_max)) return false;
      }
    }
    return true;
  }

  // The 4x4 kernel applies to 4-texel sub-blocks wholly inside the bin (a map whose width is not
  // a multiple of 4 has a last sub-block that is not), for triangles under the 32-bit budget,
  // without the per-texel instrumentation.
  bool sub_block_kernel_fits(int size, int c0) const {
    return !kInstrumented && size == 4 && steps32_ && (c0 & ~3) + 3 <= bin_col1_;
  }

  // One sub-block (a rectangle inside an aligned 4x4 block, up to 4 rows) in two 8-lane halves of
  // two rows each: lane l is column (c0 & ~3) + (l & 3) of row r0 + 2 h + (l >> 2). The same
  // integer arithmetic as chunk(): per row the edge start at the block's first column saturated
  // once plus A_k times the column (at most 3 steps), the depth plane modulo 2^64, clamp (unless
  // plane_within_format), quantize, LESS. Columns outside [c0, c1] and rows past r1 are masked;
  // a row past r1 is neither loaded nor stored (it may lie outside the map).
  template <bool kEdges>
  void sub_block_avx2(const Rect& r) {
    const SetupTriangle& tri = *tri_;
    const DepthPlane& plane = tri.depth;
    const int cs = r.c0 & ~3;
    const __m256i column = _mm256_add_epi32(quad_columns_, _mm256_set1_epi32(cs));
    const __m256i column_mask =
        _mm256_andnot_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(r.c0), column),
                            _mm256_cmpgt_epi32(_mm256_set1_epi32(r.c1 + 1), column));
    __m256i a_cs = _mm256_setzero_si256();
    if constexpr (kEdges) {
      a_cs = _mm256_mul_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(tri.A)),
                              _mm256_set1_epi64x(cs));
    }
    const uint64_t column_offset = uint64_t(int64_t(cs) - plane.col_ref) * uint64_t(plane.dZi);
    __m256i covered = _mm256_setzero_si256(), passed = _mm256_setzero_si256();
    for (int ra = r.r0; ra <= r.r1; ra += 2) {
      const bool has_b = ra + 1 <= r.r1;
      ensure_row(ra);
      if (has_b) ensure_row(ra + 1);
      const int sa = ra - bin_row0_, sb = has_b ? sa + 1 : sa;
      __m256i mask = has_b ? column_mask : _mm256_and_si256(column_mask, low_half_);
      if constexpr (kEdges) {
        __m256i va = _mm256_add_epi64(
            a_cs, _mm256_setr_epi64x(row_e_[0][sa], row_e_[1][sa], row_e_[2][sa], 0));
        __m256i vb = _mm256_add_epi64(
            a_cs, _mm256_setr_epi64x(row_e_[0][sb], row_e_[1][sb], row_e_[2][sb], 0));
        va = _mm256_blendv_epi8(va, saturate_low_, _mm256_cmpgt_epi64(saturate_low_, va));
        va = _mm256_blendv_epi8(va, saturate_high_, _mm256_cmpgt_epi64(va, saturate_high_));
        vb = _mm256_blendv_epi8(vb, saturate_low_, _mm256_cmpgt_epi64(saturate_low_, vb));
        vb = _mm256_blendv_epi8(vb, saturate_high_, _mm256_cmpgt_epi64(vb, saturate_high_));
        // [s0 s1 s2 - | s0 s1 s2 -] of rows a and b.
        const __m256i starts =
            _mm256_blend_epi32(_mm256_permutevar8x32_epi32(va, even_dwords_),
                               _mm256_permutevar8x32_epi32(vb, even_dwords_), 0xF0);
        __m256i any = _mm256_setzero_si256();
        for (int k = 0; k < 3; ++k) {
          any = _mm256_or_si256(
              any, _mm256_add_epi32(_mm256_permutevar8x32_epi32(starts, quad_edge_index_[k]),
                                    quad_step_[k]));
        }
        mask = _mm256_andnot_si256(_mm256_srai_epi32(any, 31), mask);
      }
      __m256i zl = _mm256_add_epi64(
          _mm256_set1_epi64x(int64_t(uint64_t(row_z_[sa]) + column_offset)), z_step_lo_);
      __m256i zh = _mm256_add_epi64(
          _mm256_set1_epi64x(int64_t(uint64_t(row_z_[sb]) + column_offset)), z_step_lo_);
      if (!depth_in_range_) {
        const __m256i zero = _mm256_setzero_si256();
        zl = _mm256_and_si256(zl, _mm256_cmpgt_epi64(zl, zero));
        zh = _mm256_and_si256(zh, _mm256_cmpgt_epi64(zh, zero));
        zl = _mm256_blendv_epi8(zl, z_max_v_, _mm256_cmpgt_epi64(zl, z_max_v_));
        zh = _mm256_blendv_epi8(zh, z_max_v_, _mm256_cmpgt_epi64(zh, z_max_v_));
      }
      zl = _mm256_srl_epi64(_mm256_add_epi64(zl, half_v_), guard_v_);
      zh = _mm256_srl_epi64(_mm256_add_epi64(zh, half_v_), guard_v_);
      const __m256i q = _mm256_blend_epi32(_mm256_permutevar8x32_epi32(zl, even_dwords_),
                                           _mm256_permutevar8x32_epi32(zh, even_dwords_), 0xF0);
      uint32_t* pa = target_.depth + size_t(ra) * size_t(layout_.width) + size_t(cs);
      uint32_t* pb = pa + layout_.width;
      const __m128i old_a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pa));
      const __m128i old_b =
          has_b ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(pb)) : _mm_setzero_si128();
      const __m256i old = _mm256_set_m128i(old_b, old_a);
      const __m256i not_less = _mm256_cmpeq_epi32(_mm256_min_epu32(q, old), old);
      const __m256i pass = _mm256_andnot_si256(not_less, mask);
      const __m256i merged = _mm256_blendv_epi8(old, q, pass);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(pa), _mm256_castsi256_si128(merged));
      if (has_b)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(pb), _mm256_extracti128_si256(merged, 1));
      if constexpr (kTexelCounts) {
        covered = _mm256_sub_epi32(covered, mask);
        passed = _mm256_sub_epi32(passed, pass);
      }
    }
    if constexpr (kTexelCounts) {
      covered_acc_ -= I32x8(covered);
      passed_acc_ -= I32x8(passed);
    }
  }

  // row() for 8 lanes with AVX2 intrinsics: the same integer arithmetic as chunk(), with the edge
  // and depth lanes set up once per row and stepped by 8 columns per chunk (exact: the depth
  // lanes are modulo 2^64 like the direct evaluation; an edge lane is its row start, saturated
  // once, plus A_k times the columns from the row start, within the 32-bit budget for the T - 1
  // columns of a bin row, as in traversal.cpp). A chunk moved left to stay in the bin steps
  // back by the columns it moved. The clamp is skipped when plane_within_format holds.
  template <bool kEdges>
  [[gnu::always_inline]] inline void row_avx2(int j, int c0, int c1) {
    if constexpr (!kEdges) {
      if (c1 - c0 < kLanes) {
        short_row_avx2(j, c0, c1);
        return;
      }
    }
    const int slot = j - bin_row0_;
    uint32_t* depth_row = target_.depth + size_t(j) * size_t(layout_.width);
    const SetupTriangle& tri = *tri_;
    const __m256i lane = __m256i(lane_);
    __m256i edge[3] = {};
    if constexpr (kEdges) {
      // The three row starts A_k c0 + r_k(j) in 64-bit lanes at once (|A_k| < 2^24 under the
      // 32-bit budget, so the signed 32x32 multiply is exact), saturated, narrowed, broadcast.
      // The fourth lane reads B_0, the next member, and is ignored.
      const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(tri.A));
      const __m256i r = _mm256_setr_epi64x(row_e_[0][slot], row_e_[1][slot], row_e_[2][slot], 0);
      __m256i v = _mm256_add_epi64(_mm256_mul_epi32(a, _mm256_set1_epi64x(c0)), r);
      v = _mm256_blendv_epi8(v, saturate_low_, _mm256_cmpgt_epi64(saturate_low_, v));
      v = _mm256_blendv_epi8(v, saturate_high_, _mm256_cmpgt_epi64(v, saturate_high_));
      const __m256i starts = _mm256_permutevar8x32_epi32(v, even_dwords_);  // lanes 0-2
      for (int k = 0; k < 3; ++k) {
        edge[k] = _mm256_add_epi32(_mm256_permutevar8x32_epi32(starts, _mm256_set1_epi32(k)),
                                   __m256i(step32_[k]));
      }
    }
    const DepthPlane& plane = tri.depth;
    const uint64_t z_base =
        uint64_t(row_z_[slot]) + uint64_t(int64_t(c0) - plane.col_ref) * uint64_t(plane.dZi);
    const __m256i zb = _mm256_set1_epi64x(int64_t(z_base));
    __m256i z_lo = _mm256_add_epi64(zb, z_step_lo_), z_hi = _mm256_add_epi64(zb, z_step_hi_);
    const __m256i zero = _mm256_setzero_si256();
    const bool clamp = !depth_in_range_;
    __m256i covered = zero, passed = zero;
    // The lanes in [b, c1] of each chunk, by two compares against the columns (no branch on
    // whether the chunk is full: rows of one or two chunks make that outcome random).
    const __m256i past_end = _mm256_set1_epi32(c1 + 1);
    for (int b = c0; b <= c1; b += kLanes) {
      const int start = std::min(b, bin_col1_ - kLanes + 1);
      __m256i e0 = edge[0], e1 = edge[1], e2 = edge[2], zl = z_lo, zh = z_hi;
      const __m256i column = _mm256_add_epi32(lane, _mm256_set1_epi32(start));
      __m256i mask = _mm256_andnot_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(b), column),
                                         _mm256_cmpgt_epi32(past_end, column));
      if (start != b) {  // moved left by `back` columns (the last chunk of a bin row)
        const int back = b - start;
        if constexpr (kEdges) {
          e0 = _mm256_sub_epi32(e0, _mm256_set1_epi32(int32_t(tri.A[0] * back)));
          e1 = _mm256_sub_epi32(e1, _mm256_set1_epi32(int32_t(tri.A[1] * back)));
          e2 = _mm256_sub_epi32(e2, _mm256_set1_epi32(int32_t(tri.A[2] * back)));
        }
        const __m256i dz = _mm256_set1_epi64x(int64_t(uint64_t(plane.dZi) * uint64_t(back)));
        zl = _mm256_sub_epi64(zl, dz);
        zh = _mm256_sub_epi64(zh, dz);
      }
      if constexpr (kEdges) {
        // All three non-negative iff the OR has a clear sign bit.
        const __m256i any = _mm256_or_si256(_mm256_or_si256(e0, e1), e2);
        mask = _mm256_andnot_si256(_mm256_srai_epi32(any, 31), mask);
      }
      if (clamp) {
        zl = _mm256_and_si256(zl, _mm256_cmpgt_epi64(zl, zero));
        zh = _mm256_and_si256(zh, _mm256_cmpgt_epi64(zh, zero));
        zl = _mm256_blendv_epi8(zl, z_max_v_, _mm256_cmpgt_epi64(zl, z_max_v_));
        zh = _mm256_blendv_epi8(zh, z_max_v_, _mm256_cmpgt_epi64(zh, z_max_v_));
      }
      // 0 <= z <= Zmax: the shifted value fits in 32 bits; the even dwords are the values.
      zl = _mm256_srl_epi64(_mm256_add_epi64(zl, half_v_), guard_v_);
      zh = _mm256_srl_epi64(_mm256_add_epi64(zh, half_v_), guard_v_);
      const __m256i q = _mm256_blend_epi32(_mm256_permutevar8x32_epi32(zl, even_dwords_),
                                           _mm256_permutevar8x32_epi32(zh, even_dwords_), 0xF0);
      uint32_t* p = depth_row + start;
      const __m256i old = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
      // q < old (unsigned) iff min(q, old) != old.
      const __m256i not_less = _mm256_cmpeq_epi32(_mm256_min_epu32(q, old), old);
      const __m256i pass = _mm256_andnot_si256(not_less, mask);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm256_blendv_epi8(old, q, pass));
      if constexpr (kTexelCounts) {
        covered = _mm256_sub_epi32(covered, mask);
        passed = _mm256_sub_epi32(passed, pass);
      }
      if constexpr (kEdges) {
        edge[0] = _mm256_add_epi32(edge[0], edge_step_[0]);
        edge[1] = _mm256_add_epi32(edge[1], edge_step_[1]);
        edge[2] = _mm256_add_epi32(edge[2], edge_step_[2]);
      }
      z_lo = _mm256_add_epi64(z_lo, z_chunk_);
      z_hi = _mm256_add_epi64(z_hi, z_chunk_);
    }
    if constexpr (kTexelCounts) {
      covered_acc_ -= I32x8(covered);
      passed_acc_ -= I32x8(passed);
    }
  }
#endif

#ifdef LOGPSM_HW_AVX512_ROW
  // row() with AVX-512: 16 texels per chunk, the same integer arithmetic as chunk() and
  // row_avx2. The lanes outside [c0, c1] are masked out of the load and the store (masked memory
  // operations neither fault nor write there), so a chunk starts at its segment's column, never
  // moved to stay in the bin, and only the texels that pass are stored. The depth lanes are
  // modulo 2^64 as before; the edge lanes are the row start (saturated once, as in row_avx2)
  // plus A_k times the lane: exact for the lanes inside the segment, which lie in the bin row.
  template <bool kEdges>
  [[gnu::always_inline]] inline void row_avx512(int j, int c0, int c1) {
    const int slot = j - bin_row0_;
    uint32_t* depth_row = target_.depth + size_t(j) * size_t(layout_.width);
    const SetupTriangle& tri = *tri_;
    __m512i edge[3] = {};
    if constexpr (kEdges) {
      for (int k = 0; k < 3; ++k) {
        const int64_t start =
            std::clamp<int64_t>(tri.A[k] * c0 + row_e_[k][slot], -kSaturate32, kSaturate32);
        edge[k] = _mm512_add_epi32(_mm512_set1_epi32(int32_t(start)), edge16_[k]);
      }
    }
    const DepthPlane& plane = tri.depth;
    const bool clamp = !depth_in_range_;
    // Without the clamp the quantizer's rounding half joins the base (the same sum, modulo 2^64).
    const uint64_t z_base = uint64_t(row_z_[slot]) +
                            uint64_t(int64_t(c0) - plane.col_ref) * uint64_t(plane.dZi) +
                            (clamp ? 0u : uint64_t(format_.half));
    const __m512i zb = _mm512_set1_epi64(int64_t(z_base));
    __m512i z_lo = _mm512_add_epi64(zb, z16_lo_), z_hi = _mm512_add_epi64(zb, z16_hi_);
    const __m512i zero = _mm512_setzero_si512();
    const Chunk16Constants constants = chunk16_constants();
    [[maybe_unused]] uint64_t covered = 0, passed = 0;
    for (int b = c0; b <= c1; b += 16) {
      uint32_t* p = depth_row + b;
      const int left = c1 - b + 1;
      __mmask16 mask = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1u);
      if constexpr (kEdges) {
        // All three non-negative iff the OR is.
        const __m512i any = _mm512_or_si512(_mm512_or_si512(edge[0], edge[1]), edge[2]);
        mask = _mm512_mask_cmpge_epi32_mask(mask, any, zero);
        for (int k = 0; k < 3; ++k) edge[k] = _mm512_add_epi32(edge[k], edge16_step_[k]);
      }
      const __mmask16 pass = clamp ? depth_chunk16<true>(p, mask, z_lo, z_hi, constants)
                                   : depth_chunk16<false>(p, mask, z_lo, z_hi, constants);
      if constexpr (kTexelCounts) {
        covered += uint64_t(std::popcount(unsigned(mask)));
        passed += uint64_t(std::popcount(unsigned(pass)));
      }
      z_lo = _mm512_add_epi64(z_lo, z16_chunk_);
      z_hi = _mm512_add_epi64(z_hi, z16_chunk_);
    }
    if constexpr (kTexelCounts) {
      counts_.texels_covered += covered;
      counts_.depth_passed += passed;
    }
  }
#endif

#ifdef LOGPSM_HW_AVX2_ROW
  // A depth-only row segment of at most one chunk (the common row of a thin triangle): one chunk
  // at the segment's start, moved left to stay in the bin, lanes outside [c0, c1] masked; the
  // same arithmetic as row_avx2.
  [[gnu::always_inline]] inline void short_row_avx2(int j, int c0, int c1) {
    const DepthPlane& plane = tri_->depth;
    const int start = std::min(c0, bin_col1_ - kLanes + 1);
    const uint64_t z_start = uint64_t(row_z_[j - bin_row0_]) +
                             uint64_t(int64_t(start) - plane.col_ref) * uint64_t(plane.dZi);
    const __m256i zb = _mm256_set1_epi64x(int64_t(z_start));
    __m256i zl = _mm256_add_epi64(zb, z_step_lo_), zh = _mm256_add_epi64(zb, z_step_hi_);
    const __m256i column = _mm256_add_epi32(__m256i(lane_), _mm256_set1_epi32(start));
    const __m256i mask = _mm256_andnot_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(c0), column),
                                             _mm256_cmpgt_epi32(_mm256_set1_epi32(c1 + 1), column));
    if (!depth_in_range_) {
      const __m256i zero = _mm256_setzero_si256();
      zl = _mm256_and_si256(zl, _mm256_cmpgt_epi64(zl, zero));
      zh = _mm256_and_si256(zh, _mm256_cmpgt_epi64(zh, zero));
      zl = _mm256_blendv_epi8(zl, z_max_v_, _mm256_cmpgt_epi64(zl, z_max_v_));
      zh = _mm256_blendv_epi8(zh, z_max_v_, _mm256_cmpgt_epi64(zh, z_max_v_));
    }
    zl = _mm256_srl_epi64(_mm256_add_epi64(zl, half_v_), guard_v_);
    zh = _mm256_srl_epi64(_mm256_add_epi64(zh, half_v_), guard_v_);
    const __m256i q = _mm256_blend_epi32(_mm256_permutevar8x32_epi32(zl, even_dwords_),
                                         _mm256_permutevar8x32_epi32(zh, even_dwords_), 0xF0);
    uint32_t* p = target_.depth + size_t(j) * size_t(layout_.width) + size_t(start);
    const __m256i old = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
    const __m256i not_less = _mm256_cmpeq_epi32(_mm256_min_epu32(q, old), old);
    const __m256i pass = _mm256_andnot_si256(not_less, mask);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm256_blendv_epi8(old, q, pass));
    if constexpr (kTexelCounts) {
      covered_acc_ += I32x8(mask);  // -1 per covered lane, as in chunk()
      passed_acc_ += I32x8(pass);
    }
  }
#endif

  // Tile-access tracing: a stamp per depth tile of the bin, fresh per (triangle, bin), so each
  // tile is recorded once per triangle in the order first touched, with the triangle's covered
  // texels of the tile (the record of trace.h, access_record_words).
  void begin_access_stamps() {
    const int shift = target_.access_tile_shift;
    tile_x0_ = bin_col0_ >> shift;
    tile_y0_ = bin_row0_ >> shift;
    stamp_stride_ = std::max(1, layout_.tile_size >> shift);
    const size_t needed = size_t(stamp_stride_) * size_t(stamp_stride_);
    if (scratch_.stamp.size() < needed) scratch_.stamp.assign(needed, 0);
    if (scratch_.record.size() < needed) scratch_.record.assign(needed, 0);
    if (++scratch_.next_stamp == 0) {  // wrapped: forget every stamp
      std::fill(scratch_.stamp.begin(), scratch_.stamp.end(), 0);
      scratch_.next_stamp = 1;
    }
    stamp_ = scratch_.next_stamp;
  }
  // Marks the texels i + m of row j, for each bit m of `bits`, all in i's access tile; the
  // triangle's first texel in a tile opens the tile's record. A tile's row is n <= 16 bits at a
  // multiple of n in the record's 32-bit words (trace.h), so the run lies in one word.
  void touch_run(int i, int j, uint32_t bits) {
    const int shift = target_.access_tile_shift;
    const int tx = i >> shift, ty = j >> shift;
    const size_t slot = size_t(ty - tile_y0_) * size_t(stamp_stride_) + size_t(tx - tile_x0_);
    uint32_t& s = scratch_.stamp[slot];
    if (s != stamp_) {  // the triangle's first texel in this tile: a new record (trace.h)
      s = stamp_;
      scratch_.record[slot] = accesses_->size();
      accesses_->push_back(uint32_t(ty) * uint32_t(target_.access_tiles_x) + uint32_t(tx));
      accesses_->push_back(writer_);
      accesses_->resize(accesses_->size() + size_t(access_record_words(1 << shift) - 2), 0u);
    }
    const int in_tile = (1 << shift) - 1;
    const unsigned bit = (unsigned(j & in_tile) << shift) | unsigned(i & in_tile);
    (*accesses_)[scratch_.record[slot] + 2 + bit / 32] |= bits << (bit % 32);
  }

  static constexpr int kMaxBin = kMaxBinRows;  // >= every model tile size (<= 128)
  static constexpr int kBisectRows = 8;  // row_spans: rectangles of more rows bisect each edge
  const MapLayout& layout_;
  const int64_t* rows_;
  const TraversalTarget& target_;
  TraversalCounts& counts_;
  TraversalScratch& scratch_;
  std::vector<uint32_t>* accesses_;
  const DepthFormat format_;
  const bool biased_;  // target_.bias.enabled(), read per row
  const int bin_col0_, bin_col1_, bin_row0_;
  I32x8 lane_;
  const SetupTriangle* tri_ = nullptr;
  bool steps32_ = true;  // the walk's triangle is within the 32-bit stepping budget (setup.h)
  uint32_t writer_ = 0;
  uint32_t walk_id_ = 0;
  I32x8 covered_acc_{}, passed_acc_{};
  I32x8 step32_[3];
  I64x8 step64_[3];
  I64x8 zstep_;
#ifdef LOGPSM_HW_AVX2_ROW
  // Per walk: dZi lane (two halves), dZi 8, A_k 8; per walker: the depth format's constants.
  __m256i z_step_lo_ = _mm256_setzero_si256(), z_step_hi_ = _mm256_setzero_si256();
  __m256i z_chunk_ = _mm256_setzero_si256();
  __m256i edge_step_[3] = {};
  __m256i z_max_v_ = _mm256_set1_epi64x(format_.z_max), half_v_ = _mm256_set1_epi64x(format_.half);
  __m128i guard_v_ = _mm_cvtsi32_si128(format_.guard_bits);
  __m256i even_dwords_ = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
  __m256i saturate_low_ = _mm256_set1_epi64x(-kSaturate32),
          saturate_high_ = _mm256_set1_epi64x(kSaturate32);
  // The 4x4 kernel: lane columns, the lower-half mask, per edge the start index of each half
  // and (per walk) A_k times the lane's column.
  __m256i quad_columns_ = _mm256_setr_epi32(0, 1, 2, 3, 0, 1, 2, 3);
  __m256i low_half_ = _mm256_setr_epi32(-1, -1, -1, -1, 0, 0, 0, 0);
  __m256i quad_edge_index_[3] = {_mm256_setr_epi32(0, 0, 0, 0, 4, 4, 4, 4),
                                 _mm256_setr_epi32(1, 1, 1, 1, 5, 5, 5, 5),
                                 _mm256_setr_epi32(2, 2, 2, 2, 6, 6, 6, 6)};
  __m256i quad_step_[3] = {};
  bool depth_in_range_ = false;
#endif
#ifdef LOGPSM_HW_AVX512_ROW
  // row_avx512: per walk dZi times the lanes 0-7 and 8-15, dZi 16, A_k times the lane and A_k 16;
  // per walker the constants.
  __m512i z16_lo_ = _mm512_setzero_si512(), z16_hi_ = _mm512_setzero_si512();
  __m512i z16_chunk_ = _mm512_setzero_si512();
  __m512i edge16_[3] = {}, edge16_step_[3] = {};
  __m512i lanes64_ = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
  __m512i lanes32_ = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  __m512i even_dwords16_ =
      _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
#endif
  uint32_t row_stamp_[kMaxBin] = {};
  int64_t row_offset_[3] = {};  // A_k 2^(sb-1) + C_k: the row-independent part of r_k
  double inverse_a_[3] = {};    // 1 / A_k (row_spans)
  int64_t row_e_[3][kMaxBin];
  int64_t row_z_[kMaxBin];
  int tile_x0_ = 0, tile_y0_ = 0, stamp_stride_ = 1;
  uint32_t stamp_ = 0;
};

template <bool kInstrumented, bool kCounted, bool kTexelCounts = kCounted>
inline void traverse_tile_impl(const MapLayout& layout, const int64_t* rows,
                               std::span<const SetupTriangle> triangles,
                               std::span<const uint32_t> entries, int tile_x, int tile_y,
                               const TraversalTarget& target, TraversalCounts& counts,
                               TraversalScratch& scratch, std::vector<uint32_t>* accesses) {
  const BinSize bin = target.bin;
  const int bin_col0 = tile_x * bin.width;
  const int bin_col1 = std::min(bin_col0 + bin.width, layout.width) - 1;
  const int bin_row0 = tile_y * bin.height;
  const int bin_row1 = std::min(bin_row0 + bin.height, layout.height) - 1;
  TriangleWalker<kInstrumented, kCounted, kTexelCounts> walker(
      layout, rows, target, counts, scratch, accesses, bin_col0, bin_col1, bin_row0);
  // A bin's entries point all over the set-up triangles (a random-position workload leaves no
  // locality at all): each would wait for DRAM, so the triangles a few entries ahead are
  // prefetched (every cache line of a SetupTriangle).
  constexpr size_t kPrefetchAhead = 6;
  const auto prefetch = [&](size_t e) {
    const char* bytes = reinterpret_cast<const char*>(&triangles[entries[e]]);
    for (size_t offset = 0; offset < sizeof(SetupTriangle); offset += 64) {
      __builtin_prefetch(bytes + offset, 0, 3);
    }
  };
  for (size_t e = 0; e < std::min(kPrefetchAhead, entries.size()); ++e) prefetch(e);
  for (size_t e = 0; e < entries.size(); ++e) {
    if (e + kPrefetchAhead < entries.size()) prefetch(e + kPrefetchAhead);
    const uint32_t index = entries[e];
    const SetupTriangle& tri = triangles[index];
    // The texel rectangle: bin intersected with the triangle's texel box.
    const Rect r{std::max(bin_col0, tri.col0), std::min(bin_col1, tri.col1),
                 std::max(bin_row0, tri.row0), std::min(bin_row1, tri.row1)};
    if constexpr (kCounted) {
      if (!steps32(tri, target.model_tile_size)) ++counts.triangles_step64;
    }
    walker.walk(tri, target.writer_base + index + 1, r);
  }
}

inline void traverse_tile_any(const MapLayout& layout, const int64_t* rows,
                              std::span<const SetupTriangle> triangles,
                              std::span<const uint32_t> entries, int tile_x, int tile_y,
                              const TraversalTarget& target, TraversalCounts& counts,
                              TraversalScratch& scratch, std::vector<uint32_t>* accesses) {
  if (target.writer != nullptr || target.coverage != nullptr) {
    traverse_tile_impl<true, true>(layout, rows, triangles, entries, tile_x, tile_y, target, counts,
                                   scratch, accesses);
  } else if (target.count_events && target.walk_hierarchy) {
    traverse_tile_impl<false, true>(layout, rows, triangles, entries, tile_x, tile_y, target,
                                    counts, scratch, nullptr);
  } else if (target.count_events) {  // the hierarchy's counters come from traversal_events.h
    traverse_tile_impl<false, false, true>(layout, rows, triangles, entries, tile_x, tile_y, target,
                                           counts, scratch, nullptr);
  } else {
    traverse_tile_impl<false, false>(layout, rows, triangles, entries, tile_x, tile_y, target,
                                     counts, scratch, nullptr);
  }
}
