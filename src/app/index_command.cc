// `adaptbench index DIR`: rebuilds a result directory's store (results.sqlite) from its cells/.

#include <cstdio>
#include <filesystem>
#include <string>

#include "app/commands.h"
#include "common/args.h"
#include "common/config_error.h"
#include "results/store.h"

namespace adb::app {
namespace {

void PrintHelp() {
  std::printf(
      "usage: adaptbench index DIR\n\n"
      "Rebuilds DIR/results.sqlite, the queryable index of a result directory (README.md,\n"
      "\"The result store\"), from the cell files in DIR/cells/: for directories written\n"
      "before the store existed, or to check that the store agrees with the files. Cell\n"
      "files that are not valid are listed and left out.\n\n"
      "exit status: 0 rebuilt (every cell file valid), 1 rebuilt without some invalid cell\n"
      "files, 2 bad input (no such result directory, a cell of another schema version).\n");
}

}  // namespace

int RunIndexCommand(Args args) {
  std::string dir;
  ArgReader a(args, "index");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.IsOption()) {
      a.Unknown();
    } else if (dir.empty()) {
      dir = a.arg();
    } else {
      throw ConfigError("", "", "index takes one result directory, got a second: " + a.arg());
    }
  }
  if (dir.empty()) throw ConfigError("", "", "no result directory to index");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw ConfigError(dir, "", "no such result directory");
  }
  const results::StoreRepair r = results::RebuildStore(dir);
  for (const results::UnreadableCell& c : r.invalid) {
    std::fprintf(stderr, "index: left out %s: %s\n", c.file.c_str(), c.error.c_str());
  }
  std::printf("indexed %d cells into %s\n", r.added,
              results::ResultStore::PathIn(dir).string().c_str());
  return r.invalid.empty() ? 0 : 1;
}

}  // namespace adb::app
