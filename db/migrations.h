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

/// One migration: its SQL script, then (when set) a step in C++ on the same transaction, for
/// what SQL cannot do (version 3 re-encodes the particle clouds and packs the tick messages).
/// The step returns "" or the reason it failed.
struct Migration {
  Migration(const char* script) : sql(script) {}  // NOLINT: a script alone converts
  Migration(const char* script, std::string (*then)(sqlite3*)) : sql(script), code(then) {}
  const char* sql = "";
  std::string (*code)(sqlite3*) = nullptr;
};

/// The migrations in order; current_schema_version() is their number.
const std::vector<Migration>& migration_scripts();

/// Brings `db` from its user_version up to scripts.size(): each script runs in its own
/// transaction (BEGIN IMMEDIATE, script, PRAGMA user_version = i + 1, COMMIT), so a failing
/// script leaves the database at the version before it. Versions another connection applied
/// meanwhile are skipped. Returns "" or "migration to version N: reason"; a database already
/// newer than scripts.size() gives "schema version N is newer than this binary's M".
std::string apply_migrations(sqlite3* db, const std::vector<Migration>& scripts);
/// The same with SQL scripts only.
std::string apply_migrations(sqlite3* db, const std::vector<const char*>& scripts);

}  // namespace unisat::db
