// Momenta — consistency rules of catalogue messages that a layout cannot say (the generated
// encode() calls check_rules() first; decode() re-encodes, so a decoded frame obeys them too).
#pragma once

#include <momenta/protocol/generated_codec.h>

namespace momenta {
namespace can {

// CollisionEvent: detected is (level != none); severity is 0 exactly when level is none.
template <class S>
constexpr CodecResult check_rules(const CollisionEventT<S>& m, const char* name) {
  if (m.detected != (m.level != EventLevel::kNone)) {
    return detail::fail(CodecStatus::kMalformed, name, "detected", "detected must equal (level != none)");
  }
  if ((m.severity == 0u) != (m.level == EventLevel::kNone)) {
    return detail::fail(CodecStatus::kMalformed, name, "severity", "severity must be 0 exactly when level is none");
  }
  return CodecResult{CodecStatus::kOk, name, nullptr, "ok"};
}

}  // namespace can
}  // namespace momenta
