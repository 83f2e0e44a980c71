#include "firmware/core/heap_monitor.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocs{0};
std::atomic<std::uint64_t> g_bytes{0};
std::atomic<std::uint64_t> g_hot_allocs{0};
// initial-exec: this library is linked statically into executables, so the variable lives
// in the static TLS block and reading it inside malloc never calls __tls_get_addr (which
// may itself allocate).
__attribute__((tls_model("initial-exec"))) thread_local bool t_hot = false;

inline void note(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(n, std::memory_order_relaxed);
  if (t_hot) g_hot_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace parallax::core {
std::uint64_t heap_allocations() {
  return g_allocs.load(std::memory_order_relaxed);
}
std::uint64_t heap_bytes_allocated() {
  return g_bytes.load(std::memory_order_relaxed);
}
std::uint64_t hot_thread_heap_allocations() {
  return g_hot_allocs.load(std::memory_order_relaxed);
}
void mark_this_thread_hot() {
  t_hot = true;
}
bool this_thread_is_hot() {
  return t_hot;
}
bool heap_monitor_active() {
  return true;
}
}  // namespace parallax::core

#if defined(PARALLAX_SANITIZED)

// Declared here because GCC does not ship <sanitizer/allocator_interface.h>; libasan
// exports the function for GCC and clang alike.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void* /*ptr*/, std::size_t size) {
  note(size);
}
void on_free(const volatile void* /*ptr*/) {}
[[maybe_unused]] const int g_installed =
    __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace

#else

extern "C" {
// glibc's own allocator entry points, which the counting wrappers below forward to: their
// names are reserved because they belong to the C library.
// NOLINTBEGIN(bugprone-reserved-identifier)
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
// NOLINTEND(bugprone-reserved-identifier)

void* malloc(std::size_t n) {
  note(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t n) {
  note(count * n);
  return __libc_calloc(count, n);
}
void* realloc(void* p, std::size_t n) {
  note(n);
  return __libc_realloc(p, n);
}
void free(void* p) {
  __libc_free(p);
}
void* memalign(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note(n);
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}  // extern "C"

namespace {
void* checked(void* p) {
  if (p == nullptr) std::abort();  // allocation failure: the firmware has no recovery
  return p;
}
}  // namespace

void* operator new(std::size_t n) {
  note(n);
  return checked(__libc_malloc(n == 0 ? 1 : n));
}
void* operator new[](std::size_t n) {
  note(n);
  return checked(__libc_malloc(n == 0 ? 1 : n));
}
void* operator new(std::size_t n, const std::nothrow_t& /*unused*/) noexcept {
  note(n);
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& /*unused*/) noexcept {
  note(n);
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note(n);
  return checked(__libc_memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  note(n);
  return checked(__libc_memalign(static_cast<std::size_t>(a), n == 0 ? 1 : n));
}
void operator delete(void* p) noexcept {
  __libc_free(p);
}
void operator delete[](void* p) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::size_t /*n*/) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::size_t /*n*/) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::align_val_t /*a*/) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::align_val_t /*a*/) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::size_t /*n*/, std::align_val_t /*a*/) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::size_t /*n*/, std::align_val_t /*a*/) noexcept {
  __libc_free(p);
}

#endif
