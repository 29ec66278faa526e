#include "db/packed_text.h"

#include <zstd.h>

#include <cstdint>
#include <memory>

namespace unisat::db {

namespace {
/// Texts beyond this are not packed by this store (a tick message is tens of kB).
constexpr unsigned long long kMaxText = 1ull << 30;
constexpr int kLevel = 3;

struct FreeC {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct FreeD {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

/// One context per thread, reused (a context is a few hundred kB to set up).
ZSTD_CCtx* cctx() {
  thread_local std::unique_ptr<ZSTD_CCtx, FreeC> c(ZSTD_createCCtx());
  return c.get();
}
ZSTD_DCtx* dctx() {
  thread_local std::unique_ptr<ZSTD_DCtx, FreeD> d(ZSTD_createDCtx());
  return d.get();
}

}  // namespace

std::string pack_text(const std::string& text, const std::string& prefix) {
  if (text.empty() || text.size() > kMaxText) return "";
  ZSTD_CCtx* c = cctx();
  if (!c) return "";
  ZSTD_CCtx_reset(c, ZSTD_reset_session_and_parameters);
  if (ZSTD_isError(ZSTD_CCtx_setParameter(c, ZSTD_c_compressionLevel, kLevel))) return "";
  if (ZSTD_isError(ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, 1))) return "";
  // 4 bytes a frame: a broken blob or the wrong prefix is an error, not another text.
  if (ZSTD_isError(ZSTD_CCtx_setParameter(c, ZSTD_c_checksumFlag, 1))) return "";
  if (!prefix.empty() && ZSTD_isError(ZSTD_CCtx_refPrefix(c, prefix.data(), prefix.size()))) return "";
  std::string out(ZSTD_compressBound(text.size()), '\0');
  const std::size_t n = ZSTD_compress2(c, out.data(), out.size(), text.data(), text.size());
  if (ZSTD_isError(n)) return "";  // not reached: the buffer is ZSTD_compressBound's
  out.resize(n);
  return out;
}

std::optional<std::string> unpack_text(const std::string& packed, const std::string& prefix) {
  if (packed.empty()) return std::string();
  const unsigned long long n = ZSTD_getFrameContentSize(packed.data(), packed.size());
  if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN || n == 0 || n > kMaxText) return std::nullopt;
  ZSTD_DCtx* d = dctx();
  if (!d) return std::nullopt;
  ZSTD_DCtx_reset(d, ZSTD_reset_session_and_parameters);
  if (!prefix.empty() && ZSTD_isError(ZSTD_DCtx_refPrefix(d, prefix.data(), prefix.size()))) return std::nullopt;
  std::string out(static_cast<std::size_t>(n), '\0');
  const std::size_t got = ZSTD_decompressDCtx(d, out.data(), out.size(), packed.data(), packed.size());
  if (ZSTD_isError(got) || got != n) return std::nullopt;
  return out;
}

}  // namespace unisat::db
