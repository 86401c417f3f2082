#pragma once
// The unit-interval Hermite matrices of min_snap_impl.hpp as tables (row-major, two lines per row).

namespace glassnav::detail {

// The two unit-interval matrices as tables (row-major), not computed here: an 8×8 FullPivLU inverse and
// the product Aᵀ·Q·A cost every file that includes min_snap.hpp over a second of template instantiation.
// The values are exactly those the library computed before (FullPivLU of the end map A, round-off
// included), so trajectories stay bit-identical; tests/planning/test_min_snap.cpp recomputes both.
// Exact values: the inverse is -35, -20, -5, -2/3, 35, -15, 5/2, -1/6, ... (Hermite basis of degree 7).
// clang-format off
inline constexpr double kUnitHermiteInverse[64] = {
    0x1p+0, -0x0p+0, 0x1p-52, -0x1p-55,
    -0x0p+0, -0x0p+0, -0x0p+0, -0x1p-57,
    0x1p-50, 0x1.0000000000002p+0, 0x0p+0, 0x1p-54,
    -0x1p-49, 0x0p+0, 0x0p+0, 0x1p-57,
    0x0p+0, 0x0p+0, 0x1p-1, 0x0p+0,
    0x0p+0, 0x0p+0, 0x0p+0, 0x0p+0,
    0x0p+0, 0x0p+0, 0x0p+0, 0x1.5555555555555p-3,
    0x0p+0, 0x0p+0, 0x0p+0, 0x0p+0,
    -0x1.17ffffffffffap+5, -0x1.3fffffffffffbp+4, -0x1.3fffffffffffcp+2, -0x1.555555555555fp-1,
    0x1.17ffffffffffap+5, -0x1.dfffffffffff1p+3, 0x1.3fffffffffff2p+1, -0x1.555555555554bp-3,
    0x1.4fffffffffffcp+6, 0x1.67ffffffffffep+5, 0x1.3ffffffffffffp+3, 0x1.000000000000ep+0,
    -0x1.4fffffffffffcp+6, 0x1.37ffffffffffap+5, -0x1.bfffffffffff2p+2, 0x1.ffffffffffff6p-2,
    -0x1.17ffffffffffep+6, -0x1.2p+5, -0x1.e000000000002p+2, -0x1.5555555555572p-1,
    0x1.17ffffffffffep+6, -0x1.0fffffffffffcp+5, 0x1.9fffffffffff7p+2, -0x1.ffffffffffffbp-2,
    0x1.3fffffffffffep+4, 0x1.4000000000003p+3, 0x1.0000000000003p+1, 0x1.555555555557dp-3,
    -0x1.3fffffffffffep+4, 0x1.3fffffffffffcp+3, -0x1.ffffffffffffbp+0, 0x1.5555555555553p-3,
};
inline constexpr double kUnitHermiteSnapCost[64] = {
    0x1.89c00000000eep+16, 0x1.89c000000018ep+15, 0x1.3b00000000125p+13, 0x1.a4000000002c2p+9,
    -0x1.89c00000000eep+16, 0x1.89c00000000ccp+15, -0x1.3b0000000009cp+13, 0x1.a40000000009cp+9,
    0x1.89c000000018ep+15, 0x1.9500000000228p+14, 0x1.51800000001a8p+12, 0x1.e00000000035ep+8,
    -0x1.89c000000018ep+15, 0x1.7e8000000015fp+14, -0x1.2480000000125p+12, 0x1.6800000000173p+8,
    0x1.3b00000000125p+13, 0x1.51800000001a8p+12, 0x1.2c0000000014fp+10, 0x1.e00000000028ep+6,
    -0x1.3b00000000125p+13, 0x1.24800000000e6p+12, -0x1.a400000000196p+9, 0x1.e0000000001b6p+5,
    0x1.a4000000002c2p+9, 0x1.e00000000035ep+8, 0x1.e00000000028ep+6, 0x1.00000000000f2p+4,
    -0x1.a4000000002c2p+9, 0x1.6800000000251p+8, -0x1.e000000000492p+5, 0x1.00000000002ccp+2,
    -0x1.89c00000000eep+16, -0x1.89c000000018ep+15, -0x1.3b00000000125p+13, -0x1.a4000000002c2p+9,
    0x1.89c00000000eep+16, -0x1.89c00000000ccp+15, 0x1.3b0000000009cp+13, -0x1.a40000000009cp+9,
    0x1.89c00000000ccp+15, 0x1.7e8000000015fp+14, 0x1.24800000000e6p+12, 0x1.6800000000251p+8,
    -0x1.89c00000000ccp+15, 0x1.95000000000c6p+14, -0x1.518000000009ep+12, 0x1.e0000000000d4p+8,
    -0x1.3b0000000009cp+13, -0x1.2480000000125p+12, -0x1.a400000000196p+9, -0x1.e000000000492p+5,
    0x1.3b0000000009cp+13, -0x1.518000000009ep+12, 0x1.2c00000000072p+10, -0x1.e0000000000acp+6,
    0x1.a40000000009cp+9, 0x1.6800000000173p+8, 0x1.e0000000001b6p+5, 0x1.00000000002ccp+2,
    -0x1.a40000000009cp+9, 0x1.e0000000000d4p+8, -0x1.e0000000000acp+6, 0x1.000000000003p+4,
};
// clang-format on

}  // namespace glassnav::detail
