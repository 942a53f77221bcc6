#pragma once
/// Four float lanes in one SSE register, for shading a packet's hits side by
/// side (Tracer::shadePrimaryPacket). Each operation is one IEEE single
/// operation per lane, the very one the scalar code does (baseline x86-64:
/// no FMA, so no contraction either side), so a lane's result is the scalar
/// result bit for bit when the same operations run in the same order.
#include <emmintrin.h>

#include <cstdint>

namespace specula::lanes {

struct F4 {
    __m128 v;
    F4() = default;
    F4(__m128 x) : v(x) {}
    explicit F4(float s) : v(_mm_set1_ps(s)) {}
    static F4 load(const float* p) { return _mm_load_ps(p); }
    void store(float* p) const { _mm_store_ps(p, v); }
};
inline F4 operator+(F4 a, F4 b) {
    return _mm_add_ps(a.v, b.v);
}
inline F4 operator-(F4 a, F4 b) {
    return _mm_sub_ps(a.v, b.v);
}
inline F4 operator*(F4 a, F4 b) {
    return _mm_mul_ps(a.v, b.v);
}
inline F4 operator/(F4 a, F4 b) {
    return _mm_div_ps(a.v, b.v);
}
/// -a as the scalar unary minus: the sign bit flipped.
inline F4 neg(F4 a) {
    return _mm_xor_ps(a.v, _mm_set1_ps(-0.f));
}
inline F4 sqrt(F4 a) {
    return _mm_sqrt_ps(a.v);
}
/// std::fmax(a, 0) where a NaN gives 0 (maxps returns its second operand then).
inline F4 maxZero(F4 a) {
    return _mm_max_ps(a.v, _mm_setzero_ps());
}

/// Lane masks: all ones where true. Each comparison is the scalar one,
/// NaN included (a < b, a <= b and a > b false; a != b true).
struct M4 {
    __m128 v;
    M4() = default;
    M4(__m128 x) : v(x) {}
    int bits() const { return _mm_movemask_ps(v); }
    bool any() const { return bits() != 0; }
};
inline M4 operator&(M4 a, M4 b) {
    return _mm_and_ps(a.v, b.v);
}
/// a and not b.
inline M4 andNot(M4 a, M4 b) {
    return _mm_andnot_ps(b.v, a.v);
}
inline M4 lt(F4 a, F4 b) {
    return _mm_cmplt_ps(a.v, b.v);
}
inline M4 gt(F4 a, F4 b) {
    return _mm_cmpgt_ps(a.v, b.v);
}
inline M4 le(F4 a, F4 b) {
    return _mm_cmple_ps(a.v, b.v);
}
inline M4 eq(F4 a, F4 b) {
    return _mm_cmpeq_ps(a.v, b.v);
}
inline M4 ne(F4 a, F4 b) {
    return _mm_cmpneq_ps(a.v, b.v);
}
/// !(a <= b): true for a NaN, as the scalar `if (a <= b) ...; else` has it.
inline M4 notLe(F4 a, F4 b) {
    return _mm_cmpnle_ps(a.v, b.v);
}
/// Where m: a, else b (bit for bit, NaN payloads and zero signs kept).
inline F4 select(M4 m, F4 a, F4 b) {
    return _mm_or_ps(_mm_and_ps(m.v, a.v), _mm_andnot_ps(m.v, b.v));
}
inline M4 operator|(M4 a, M4 b) {
    return _mm_or_ps(a.v, b.v);
}
inline F4 abs(F4 a) {
    return _mm_andnot_ps(_mm_set1_ps(-0.f), a.v);
}
/// ray_offset.cpp's nextToward on each lane: one ulp up where `up`, down
/// where `down`, unchanged elsewhere and where v is not finite; a zero goes
/// to the smallest denormal of the direction's sign.
inline F4 nextToward(F4 v, M4 up, M4 down) {
    const __m128i bits = _mm_castps_si128(v.v), one = _mm_set1_epi32(1);
    const M4 finite = _mm_cmplt_ps(abs(v).v, _mm_set1_ps(__builtin_inff()));
    const M4 positive = _mm_cmpgt_ps(v.v, _mm_setzero_ps());
    // Away from zero (one more ulp of magnitude) where the sign and the direction agree.
    const M4 away = (positive & up) | andNot(down, positive);
    const F4 stepped =
        select(away, F4(_mm_castsi128_ps(_mm_add_epi32(bits, one))), F4(_mm_castsi128_ps(_mm_sub_epi32(bits, one))));
    const F4 tiny = select(up, F4(_mm_castsi128_ps(one)), F4(_mm_castsi128_ps(_mm_set1_epi32(int(0x80000001u)))));
    const M4 zero = _mm_cmpeq_ps(v.v, _mm_setzero_ps());
    return select((up | down) & finite, select(zero, tiny, stepped), v);
}

/// The mask of lanes whose bit is set in `bits` (bit i: lane i).
inline M4 fromBits(int bits) {
    const __m128i lane = _mm_set_epi32(8, 4, 2, 1);
    const __m128i b = _mm_and_si128(_mm_set1_epi32(bits), lane);
    return _mm_castsi128_ps(_mm_cmpeq_epi32(b, lane));
}

}  // namespace specula::lanes
