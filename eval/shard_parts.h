#pragma once
/// The part files of one sharded sweep or bench (`--shard I/N --out PART.json`),
/// checked as a whole for `specula merge`: each is a part of that kind, of the
/// first part's shard count, row count and identity; no shard repeats or is
/// missing; every row is in exactly one part, the part of its own shard
/// (row k belongs to shard k mod N). Errors name the part file.
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace specula {

/// `kind` is "sweep" or "bench" (the parts' `specula_part`). For every part
/// `onPart(part, p)` reads what the caller needs from it (part 0: the
/// table's settings and `rows_total`); for every row record, after its index
/// is checked, `onRow(record, index)` stores it. Returns the shard count.
int walkShardParts(const std::string& kind, const std::vector<nlohmann::json>& parts,
                   const std::vector<std::string>& names,
                   const std::function<void(const nlohmann::json& part, size_t p, const std::string& where)>& onPart,
                   const std::function<void(const nlohmann::json& row, size_t index)>& onRow);

}  // namespace specula
