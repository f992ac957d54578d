#pragma once
/// \file
/// Compiler portability macros used throughout granlayer.

/// Lets an empty policy member take no storage. MSVC spells the attribute differently.
#if defined(_MSC_VER) && !defined(__clang__)
#define GRANLAYER_NO_UNIQUE_ADDRESS [[msvc::no_unique_address]]
#else
#define GRANLAYER_NO_UNIQUE_ADDRESS [[no_unique_address]]
#endif

/// Asks the compiler to inline a small function into a hot loop even when its size heuristics
/// would not (a call there costs more than the function's body).
#if defined(__GNUC__) || defined(__clang__)
#define GRANLAYER_INLINE [[gnu::always_inline]] inline
#elif defined(_MSC_VER)
#define GRANLAYER_INLINE __forceinline
#else
#define GRANLAYER_INLINE inline
#endif

/// Library version, kept in step with the CMake project version.
#define GRANLAYER_VERSION_MAJOR 0
#define GRANLAYER_VERSION_MINOR 1
#define GRANLAYER_VERSION_PATCH 0

namespace granlayer::detail {

/// Asks for the cache line holding `address` ahead of its use; a no-op where the compiler
/// offers no prefetch. Only a hint: a wrong address costs a wasted fetch, never a fault.
inline void prefetch(const void* address) noexcept {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(address);
#else
  (void)address;
#endif
}

/// The same, for a line about to be written: the core asks for it in a state it can write.
inline void prefetch_for_write(const void* address) noexcept {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(address, 1);
#else
  (void)address;
#endif
}

}  // namespace granlayer::detail
