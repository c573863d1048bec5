// When a skinned normal (or tangent) counts as zero-length: the test that sends a vertex down
// its method's fallback chain (normal_methods.h). Shared by the skinning job (skinning_job.h),
// its kernels (kernel/) and the tangent projection.
#pragma once

namespace skinray {

// "Zero-length" means |n|^2 <= kZeroNormalLength2, or |n|^2 <= kDegenerateSine2 times the
// squared length of a well-conditioned result (|J t1|^2 |J t2|^2 for exact, |A|_F^4 for eq2,
// |A|_F^2 for blended, |Q|_F^2 for eq3, |r|^4 |S|_F^4 for rotation): there the direction is
// float rounding noise, e.g. a rank-1 J where a bone is scaled to zero.
inline constexpr float kZeroNormalLength2 = 1e-30f;
inline constexpr float kDegenerateSine2 = 1e-12f;  // sine of 1e-6

}  // namespace skinray
