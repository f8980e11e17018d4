// momenta-sil — lists of a struct's members written once: JSON fields named after the
// members they report, and copies between structs whose members share their names.
//
// Why: summary.json, suite_summary.json, quality.json (and its shards) and the thresholds
// file name most figures exactly as the result structs do. Written one by one
// (`x["t_detect_s"] = e.t_detect_s;`) every writer was a long list of same-shaped lines
// that spelled each name twice; a typo in either half wrote a wrong key or a wrong figure.
// Here the list names each member once and its key is the member's name (#m), in the order
// listed. The value is assigned exactly as the one-by-one line did (j[key] = v, or
// text::or_null(v)), so the bytes of the files are unchanged. Keys that are not a member's
// name, and values that are computed, stay explicit lines at their place in the order.
//
// Built on NLOHMANN_JSON_PASTE, the member-list expansion behind nlohmann's own
// NLOHMANN_DEFINE_TYPE_* macros (1 to 63 names). Those macros themselves do not fit: in
// nlohmann-json 3.11.2 (Debian 12) they write nlohmann::json, not the ordered_json the files
// are written with, and every member, without the "missing -> null" figures.
#pragma once

#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

namespace momenta::sil_runner::member_lists {

// j[key] = v: the member as nlohmann converts it.
struct Put {
  nlohmann::ordered_json& j;
  template <class T>
  void operator()(const char* key, const T& v) const {
    j[key] = v;
  }
};

// j[key] = v, or null when v < 0: a figure kept as -1 when not reached (text::or_null).
struct PutOrNull {
  nlohmann::ordered_json& j;
  template <class T>
  void operator()(const char* key, T v) const {
    j[key] = text::or_null(v);
  }
};

}  // namespace momenta::sil_runner::member_lists

#define MOMENTA_MEMBER_LISTS_VISIT_(m) momenta_member_f(#m, momenta_member_obj.m);
#define MOMENTA_MEMBER_LISTS_COPY_(m) momenta_member_dst.m = momenta_member_src.m;

// f("m", obj.m) for each member m listed, in that order (obj non-const: f may write it).
#define MOMENTA_VISIT_MEMBERS(f, obj, ...)                                                  \
  do {                                                                                     \
    auto&& momenta_member_f = (f);                                                         \
    auto&& momenta_member_obj = (obj);                                                     \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(MOMENTA_MEMBER_LISTS_VISIT_, __VA_ARGS__))    \
  } while (false)

// j["m"] = obj.m for each member m listed, in that order (j an ordered_json object).
#define MOMENTA_JSON_MEMBERS(j, obj, ...) \
  MOMENTA_VISIT_MEMBERS((::momenta::sil_runner::member_lists::Put{j}), obj, __VA_ARGS__)

// j["m"] = obj.m, or null when obj.m < 0 (not reached / not measured), for each member m.
#define MOMENTA_JSON_MEMBERS_OR_NULL(j, obj, ...) \
  MOMENTA_VISIT_MEMBERS((::momenta::sil_runner::member_lists::PutOrNull{j}), obj, __VA_ARGS__)

// dst.m = src.m for each member m listed: a figure two structs keep under the same name.
#define MOMENTA_COPY_MEMBERS(dst, src, ...)                                                 \
  do {                                                                                     \
    auto& momenta_member_dst = (dst);                                                      \
    const auto& momenta_member_src = (src);                                                \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(MOMENTA_MEMBER_LISTS_COPY_, __VA_ARGS__))     \
  } while (false)
