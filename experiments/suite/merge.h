// `pendubench merge`: shards' (or the C++ and the Python runners') folders of one suite file into
// one folder, as if one sweep had run them all.
#pragma once

#include <string>
#include <vector>

namespace pendubench {

// Joins the folders into out_dir: same suite hash, same resolved instances, same header, no run
// twice; rows in run order. Folders that ran different variants of one suite file merge too: the
// manifest lists every folder's variants. Throws std::invalid_argument before writing anything.
void MergeRuns(const std::vector<std::string>& dirs, const std::string& out_dir);

}  // namespace pendubench
