// Texts and blobs as the store keeps them from schema version 3 on: a zstd frame (Debian's
// libzstd), optionally made against a prefix. A tick message of Base is JSON of 20 to 30 kB
// whose keys, labels and structure repeat, and much of it (the plan in force, every label's
// name and shape) is the same as the tick before: packed against the previous tick's message
// it takes about a sixth of its text (docs/operations.md, "What a tick stores"). The store packs
// on write and unpacks on read: every Store method still takes and gives the text.
//
//   packed  one zstd frame (RFC 8878) with its content size and checksum, made at level 3 with `prefix`
//           referenced as a raw prefix (ZSTD_CCtx_refPrefix) when one is given; the empty text
//           packs to the empty blob
#pragma once

#include <optional>
#include <string>

namespace unisat::db {

std::string pack_text(const std::string& text, const std::string& prefix = "");
/// The text of a packed blob (with the prefix it was packed with); nullopt when the blob is not
/// one (not a zstd frame, a broken one, one without its size, another prefix).
std::optional<std::string> unpack_text(const std::string& packed, const std::string& prefix = "");

}  // namespace unisat::db
