#pragma once
// Runs a function in a forked child whose heap is capped, and reports how it ended: the way to
// prove a reader or decoder rejects an absurd header before allocating what it claims.
// Under AddressSanitizer (which reserves terabytes of shadow, so RLIMIT_AS cannot be used) the cap
// is enforced by a sanitizer malloc hook that sees every malloc and operator new, Eigen's included.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>

#include "base/error.h"

#if defined(__SANITIZE_ADDRESS__)
#define BAP_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BAP_TEST_ASAN 1
#endif
#endif
#ifdef BAP_TEST_ASAN
// From <sanitizer/allocator_interface.h>, which clang ships and GCC does not; both runtimes export it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

namespace bap::test {

enum class Ended { input_error, usage_error, returned, bad_alloc, other_exception, over_limit, crashed };

inline const char* ended_name(Ended e) {
  switch (e) {
    case Ended::input_error: return "InputError";
    case Ended::usage_error: return "UsageError";
    case Ended::returned: return "returned normally";
    case Ended::bad_alloc: return "std::bad_alloc (it tried to allocate past the cap)";
    case Ended::other_exception: return "another exception";
    case Ended::over_limit: return "an allocation above the cap";
    case Ended::crashed: return "a crash";
  }
  return "?";
}

namespace impl {
#ifdef BAP_TEST_ASAN
inline std::size_t cap_bytes = 0;
inline void cap_hook(const volatile void*, std::size_t size) {
  if (size > cap_bytes) {
    std::fprintf(stderr, "memory_limit: allocation of %zu bytes above the cap of %zu\n", size, cap_bytes);
    std::_Exit(static_cast<int>(Ended::over_limit));
  }
}
inline void free_hook(const volatile void*) {}
#else
inline std::size_t mapped_bytes() {
  std::ifstream in("/proc/self/statm");
  std::size_t pages = 0;
  in >> pages;
  return pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}
#endif
}  // namespace impl

// Runs f() in a child where no single allocation (ASan) or no growth of the address space (otherwise)
// may exceed cap_bytes.
template <class F>
Ended run_with_memory_cap(std::size_t cap_bytes, F f) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return Ended::crashed;
  if (pid == 0) {
#ifdef BAP_TEST_ASAN
    impl::cap_bytes = cap_bytes;
    __sanitizer_install_malloc_and_free_hooks(impl::cap_hook, impl::free_hook);
#else
    const rlim_t limit = impl::mapped_bytes() + cap_bytes;
    rlimit rl{limit, limit};
    setrlimit(RLIMIT_AS, &rl);
#endif
    Ended e = Ended::returned;
    try {
      f();
    } catch (const InputError&) {
      e = Ended::input_error;
    } catch (const UsageError&) {
      e = Ended::usage_error;
    } catch (const std::bad_alloc&) {
      e = Ended::bad_alloc;
    } catch (...) {
      e = Ended::other_exception;
    }
    std::_Exit(static_cast<int>(e));
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status)) return Ended::crashed;
  const int code = WEXITSTATUS(status);
  return code <= static_cast<int>(Ended::crashed) ? static_cast<Ended>(code) : Ended::crashed;
}

}  // namespace bap::test
