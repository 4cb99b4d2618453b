/* Compile-time checks of layout facts, usable from C99, C11 and C++. */
#ifndef GAIT_STATIC_ASSERT_H
#define GAIT_STATIC_ASSERT_H

#if defined(__cplusplus)
#define GAIT_STATIC_ASSERT(cond, msg) static_assert(cond, msg)
#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define GAIT_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)
#else
#define GAIT_SA_CAT2(a, b) a##b
#define GAIT_SA_CAT(a, b) GAIT_SA_CAT2(a, b)
#define GAIT_STATIC_ASSERT(cond, msg) typedef char GAIT_SA_CAT(gait_static_assert_, __LINE__)[(cond) ? 1 : -1]
#endif

#endif
