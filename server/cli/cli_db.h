// `unisat db check PATH [--full]`: the integrity check of a mission database (db/integrity.h)
// in the foreground, with its progress on stderr and its report on stdout. The server does
// not run it at start (it would read the whole file before listening); this is where an
// operator runs it, on a stopped server's file or beside a running one (it writes nothing).
#pragma once

#include <string>
#include <vector>

namespace unisat::cli {

/// Exit code: 0 the file is sound, 1 the check found corruption, 2 bad arguments or a file
/// that could not be checked (missing, not SQLite, another application's database).
int run_db(const std::vector<std::string>& args);

}  // namespace unisat::cli
