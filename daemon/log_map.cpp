#include "daemon/log_map.hpp"

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <mutex>
#include <sys/mman.h>
#include <unistd.h>

namespace stewart::daemon {

namespace {

// The SIGBUS handler's table of live mappings (lock-free: the handler only reads it).
struct Slot {
  std::atomic<std::uintptr_t> base{0}, len{0};
  std::atomic<long> shrunk_from{-1};
};
constexpr int kSlots = 64;
std::array<Slot, kSlots> g_slots;
std::uintptr_t g_page = 4096;
struct sigaction g_previous {};

void keepMinimum(std::atomic<long>& v, long x) {
  long cur = v.load();
  while ((cur < 0 || x < cur) && !v.compare_exchange_weak(cur, x)) {}
}

// A fault inside a mapping: the file shrank under it. From the faulting page to the mapping's end,
// zero pages take the place of the file's (mmap is a plain system call on Linux, safe here); the
// faulting access is then repeated and reads zeros. Anything else: the previous disposition.
void onSigbus(int sig, siginfo_t* info, void* context) {
  const auto addr = reinterpret_cast<std::uintptr_t>(info->si_addr);
  for (Slot& s : g_slots) {
    const std::uintptr_t b = s.base.load(std::memory_order_acquire), n = s.len.load(std::memory_order_acquire);
    if (b == 0 || addr < b || addr >= b + n) continue;
    const std::uintptr_t page = addr & ~(g_page - 1);
    void* r = ::mmap(reinterpret_cast<void*>(page), b + n - page, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0);
    if (r == MAP_FAILED) break;
    keepMinimum(s.shrunk_from, static_cast<long>(page - b));
    return;
  }
  if (g_previous.sa_flags & SA_SIGINFO) {
    if (g_previous.sa_sigaction) return g_previous.sa_sigaction(sig, info, context);
  } else if (g_previous.sa_handler != SIG_DFL && g_previous.sa_handler != SIG_IGN) {
    return g_previous.sa_handler(sig);
  }
  // The default action: restored; a fault then recurs under it, a sent signal is raised again.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(SIGBUS, &dfl, nullptr);
  if (info->si_code <= 0) ::raise(SIGBUS);
}

// Installed at every mapping unless it is in place: whoever replaced it since (a test framework
// does, per test case) becomes the previous disposition.
void installHandler() {
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  g_page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  struct sigaction now {};
  ::sigaction(SIGBUS, nullptr, &now);
  if ((now.sa_flags & SA_SIGINFO) && now.sa_sigaction == onSigbus) return;
  struct sigaction sa {};
  sa.sa_sigaction = onSigbus;
  sa.sa_flags = SA_SIGINFO;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGBUS, &sa, &g_previous);
}

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}
std::uint64_t be64(const unsigned char* p) { return (std::uint64_t{be32(p)} << 32) | be32(p + 4); }

}  // namespace

std::shared_ptr<LogMapping> LogMapping::map(int fd, long size) {
  if (size <= 0) return nullptr;
  installHandler();
  int slot = -1;
  for (int i = 0; i < kSlots && slot < 0; ++i) {
    std::uintptr_t expected = 0;
    // len 1 reserves the slot; the handler ignores it until base and len are set.
    if (g_slots[static_cast<std::size_t>(i)].len.compare_exchange_strong(expected, 1)) slot = i;
  }
  if (slot < 0) return nullptr;  // more live mappings than the table holds: LCM's reader instead
  void* p = ::mmap(nullptr, static_cast<std::size_t>(size), PROT_READ, MAP_SHARED, fd, 0);
  Slot& s = g_slots[static_cast<std::size_t>(slot)];
  if (p == MAP_FAILED) {
    s.len.store(0);
    return nullptr;
  }
  ::madvise(p, static_cast<std::size_t>(size), MADV_SEQUENTIAL);
  s.shrunk_from.store(-1);
  s.len.store(static_cast<std::uintptr_t>(size), std::memory_order_release);
  s.base.store(reinterpret_cast<std::uintptr_t>(p), std::memory_order_release);
  return std::shared_ptr<LogMapping>(new LogMapping(static_cast<unsigned char*>(p), size, slot));
}

LogMapping::~LogMapping() {
  Slot& s = g_slots[static_cast<std::size_t>(slot_)];
  s.base.store(0, std::memory_order_release);
  ::munmap(base_, static_cast<std::size_t>(size_));
  s.len.store(0, std::memory_order_release);
}

long LogMapping::shrunkFrom() const { return g_slots[static_cast<std::size_t>(slot_)].shrunk_from.load(); }

void LogMapping::release(long from, long to) const {
  // Whole pages inside [from, to) only: the pages around stay mapped.
  const auto pg = static_cast<long>(g_page);
  const long a = (from + pg - 1) / pg * pg, b = to / pg * pg;
  if (b > a) ::madvise(base_ + a, static_cast<std::size_t>(b - a), MADV_DONTNEED);
}

long findSyncWord(const unsigned char* bytes, long size, long from) {
  if (from < 0) from = 0;
  const unsigned char* p = bytes + from;
  const unsigned char* end = bytes + size;
  while (end - p >= 4) {
    p = static_cast<const unsigned char*>(std::memchr(p, 0xED, static_cast<std::size_t>(end - p - 3)));
    if (!p) return -1;
    if (be32(p) == kLcmSyncWord) return p - bytes;
    ++p;
  }
  return -1;
}

Parse parseEventAt(const unsigned char* bytes, long size, long from, MappedEvent& e) {
  const long at = findSyncWord(bytes, size, from);
  if (at < 0) return Parse::End;
  long p = at + 4;
  if (size - p < 24) return Parse::End;
  const unsigned char* h = bytes + p;
  const auto channellen = static_cast<std::int32_t>(be32(h + 16));
  const auto datalen = static_cast<std::int32_t>(be32(h + 20));
  if (channellen <= 0 || channellen >= 1000 || datalen < 0) return Parse::Bad;
  p += 24;
  if (size - p < channellen) return Parse::End;
  e.channel = reinterpret_cast<const char*>(bytes + p);
  p += channellen;
  if (size - p < datalen) return Parse::End;
  e.data = bytes + p;
  p += datalen;
  // LCM checks that a sync word follows; with fewer than 4 bytes left it reads them and accepts.
  Parse r = Parse::Event;
  if (size - p >= 4) {
    if (be32(bytes + p) != kLcmSyncWord) return Parse::Bad;
  } else {
    p = size;
    r = Parse::EventAtEnd;
  }
  e.eventnum = static_cast<std::int64_t>(be64(h));
  e.timestamp = static_cast<std::int64_t>(be64(h + 8));
  e.channellen = channellen;
  e.datalen = datalen;
  e.begin = at;
  e.end = p;
  return r;
}

}  // namespace stewart::daemon
