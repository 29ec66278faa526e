// Base64 (RFC 4648 section 4: the standard alphabet, with "=" padding), for binary data in
// JSON: the particle blobs of a mission bundle (api/wire/mission_bundle.h).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace unisat::api {

/// The base64 text of `bytes`: 4 characters per 3 bytes, the last group padded with "=".
std::string base64_encode(std::string_view bytes);

/// The bytes of base64 `text`, or nullopt when it is not canonical base64: a length that is not
/// a multiple of 4, a character outside the alphabet (whitespace and line breaks included), "="
/// anywhere but as one or two final characters, or non-zero bits in the padding (RFC 4648
/// section 3.5). Strict so that every accepted text is what base64_encode gives for its bytes.
std::optional<std::string> base64_decode(std::string_view text);

}  // namespace unisat::api
