// Versioned schema migrations of the mission store. Script i (0-based) migrates a database
// at schema version i to version i + 1; the version is the database's PRAGMA user_version.
// Only db/store.cpp and the tests use this header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

struct sqlite3;

namespace unisat::db {

/// PRAGMA application_id of a mission database ("UniS"), set by the first migration.
constexpr std::int32_t kApplicationId = 0x556E6953;

/// The schema scripts in order; current_schema_version() is their number.
const std::vector<const char*>& migration_scripts();

/// Brings `db` from its user_version up to scripts.size(): each script runs in its own
/// transaction (BEGIN IMMEDIATE, script, PRAGMA user_version = i + 1, COMMIT), so a failing
/// script leaves the database at the version before it. Versions another connection applied
/// meanwhile are skipped. Returns "" or "migration to version N: reason"; a database already
/// newer than scripts.size() gives "schema version N is newer than this binary's M".
std::string apply_migrations(sqlite3* db, const std::vector<const char*>& scripts);

}  // namespace unisat::db
