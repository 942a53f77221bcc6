#include "eval/shard_parts.h"

#include <map>

#include "core/base/error.h"

namespace specula {

using json = nlohmann::json;

int walkShardParts(const std::string& kind, const std::vector<json>& parts, const std::vector<std::string>& names,
                   const std::function<void(const json& part, size_t p, const std::string& where)>& onPart,
                   const std::function<void(const json& row, size_t index)>& onRow) {
    if (parts.empty()) throw Error("merge: no part files given");
    auto where = [&](size_t p) { return names.size() > p ? names[p] : "part " + std::to_string(p); };
    int shards = -1;
    size_t total = 0;
    json identity;
    std::map<int, size_t> shardFile;
    std::vector<bool> have;
    for (size_t p = 0; p < parts.size(); ++p) {
        const json& j = parts[p];
        try {
            if (!j.is_object() || j.value("specula_part", "") != kind)
                throw Error("not a " + kind + " part file (written by `specula " + kind +
                            " ... --shard I/N --out FILE.json`)");
            int n = j.at("shards"), i = j.at("shard");
            if (p == 0) {
                shards = n;
                total = j.at("rows_total");
                identity = j.at("identity");
                have.assign(total, false);
            } else {
                if (n != shards || j.at("rows_total").get<size_t>() != total)
                    throw Error("is a shard of " + std::to_string(n) + ", but " + where(0) + " of " +
                                std::to_string(shards));
                if (j.at("identity") != identity) throw Error("is a part of another " + kind + " than " + where(0));
            }
            if (i < 0 || i >= shards) throw Error("shard " + std::to_string(i) + " is out of range");
            if (shardFile.count(i)) throw Error("repeats shard " + std::to_string(i) + " of " + where(shardFile[i]));
            shardFile[i] = p;
            onPart(j, p, where(p));
            for (const json& rec : j.at("rows")) {
                const size_t index = rec.at("index").get<size_t>();
                if (index >= total || have[index]) throw Error("row " + std::to_string(index) + " is out of place");
                if (int(index % size_t(shards)) != i)
                    throw Error("row " + std::to_string(index) + " is not of its shard");
                have[index] = true;
                onRow(rec, index);
            }
        } catch (const Error& e) {
            throw Error(where(p) + ": " + e.what());
        } catch (const json::exception& e) {
            throw Error(where(p) + ": not a " + kind + " part file (" + e.what() + ")");
        }
    }
    for (int i = 0; i < shards; ++i)
        if (!shardFile.count(i))
            throw Error("merge: shard " + std::to_string(i) + " of " + std::to_string(shards) + " is missing");
    for (size_t i = 0; i < total; ++i)
        if (!have[i]) throw Error("merge: row " + std::to_string(i) + " is in no part file");
    return shards;
}

}  // namespace specula
