// The undo journal. Before a change touches anything it copies, in the same transaction, the
// rows it will alter or remove (cluster row, example rows, the skeletons they reference) into
// journal_clusters / journal_examples / journal_skeletons under one journal entry; the entry
// also names the rows the change creates. Undo deletes what the change created or altered and
// puts the copies back, so the data tables hold exactly what they held before. Undo is strictly
// newest-first, so row ids freed by a change are still free when it is undone.
#include "database_impl.hpp"

namespace dx {

namespace {

std::string copy_into_journal(const TableColumns& table, std::string_view where) {
  const std::string columns = column_list(table);
  return fmt::format("INSERT INTO journal_{0} (journal_id, {1}) SELECT ?1, {1} FROM {0} WHERE {2}", table.table, columns,
                     where);
}

std::string restore_from_journal(const TableColumns& table, std::string_view verb) {
  const std::string columns = column_list(table);
  return fmt::format("{0} INTO {1} ({2}) SELECT {2} FROM journal_{1} WHERE journal_id = ?1 ORDER BY id", verb,
                     table.table, columns);
}

// UPDATE clusters SET (name, ...) = (SELECT name, ... FROM journal_clusters ...) WHERE id = ?2.
std::string update_cluster_from_journal() {
  TableColumns without_id = cluster_columns();
  without_id.v1.erase(without_id.v1.begin());  // "id"
  const std::string columns = column_list(without_id);
  return fmt::format("UPDATE clusters SET ({0}) = (SELECT {0} FROM journal_clusters WHERE journal_id = ?1) WHERE id = ?2",
                     columns);
}

}  // namespace

std::string describe_change(std::string_view kind, std::string_view example, std::string_view cluster) {
  return fmt::format("{} of '{}' in cluster '{}'", kind, example, cluster);
}

Result<int64_t> GestureDatabase::Impl::journal_record(const JournalChange& change) {
  auto insert = sql::Statement::prepare(
      db, "INSERT INTO journal (kind, description, cluster_id, cluster_created) VALUES (?1, ?2, ?3, ?4)");
  if (!insert) return sql_fail("writing the journal", insert.error().message);
  insert->bind(1, change.kind).bind(2, change.description).bind(3, change.cluster_id);
  insert->bind(4, int64_t(change.cluster_created));
  if (auto s = insert->run(); !s) return sql_fail("writing the journal", s.message());
  const int64_t id = sqlite3_last_insert_rowid(db.get());

  if (!change.cluster_created)
    if (auto s = run("writing the journal", copy_into_journal(cluster_columns(), "id = ?2"), {id, change.cluster_id}); !s)
      return s.error();
  for (int64_t example_id : change.example_ids)
    if (auto s = run("writing the journal", copy_into_journal(example_columns(), "id = ?2"), {id, example_id}); !s)
      return s.error();
  const std::string skeletons = copy_into_journal(
      skeleton_columns(),
      "id IN (SELECT skeleton_id FROM journal_clusters WHERE journal_id = ?1 "
      "UNION SELECT skeleton_id FROM journal_examples WHERE journal_id = ?1)");
  if (auto s = run("writing the journal", skeletons, {id}); !s) return s.error();

  // Bounded: the oldest entries beyond kGestureJournalLength go.
  if (auto s = run("trimming the journal",
                   "DELETE FROM journal WHERE id NOT IN (SELECT id FROM journal ORDER BY id DESC LIMIT ?1)",
                   {kGestureJournalLength});
      !s)
    return s.error();
  for (const char* table : {"journal_skeletons", "journal_clusters", "journal_examples"})
    if (auto s = run("trimming the journal",
                     fmt::format("DELETE FROM {} WHERE journal_id NOT IN (SELECT id FROM journal)", table), {});
        !s)
      return s.error();
  return id;
}

Status GestureDatabase::Impl::journal_created_example(int64_t journal_id, int64_t example_id) {
  return run("writing the journal", "UPDATE journal SET created_example_id = ?2 WHERE id = ?1", {journal_id, example_id});
}

Result<std::string> GestureDatabase::Impl::journal_undo() {
  auto last = sql::Statement::prepare(
      db, "SELECT id, description, cluster_id, cluster_created, created_example_id FROM journal ORDER BY id DESC LIMIT 1");
  if (!last) return sql_fail("reading the journal", last.error().message);
  auto found = last->step();
  if (!found) return sql_fail("reading the journal", found.error().message);
  if (!*found) return fail("nothing to undo (the change journal is empty)");
  const int64_t id = last->integer(0), cluster_id = last->integer(2);
  const std::string description = last->text(1);
  const bool cluster_created = last->integer(3) != 0;
  const int64_t created_example = last->integer(4);  // 0 (NULL) when the change created none

  // Skeletons first: the restored cluster and example rows refer to them.
  if (auto s = run("undoing", restore_from_journal(skeleton_columns(), "INSERT OR IGNORE"), {id}); !s) return s.error();
  if (auto s = run("undoing", "DELETE FROM examples WHERE id = ?1", {created_example}); !s) return s.error();
  if (auto s = run("undoing", "DELETE FROM examples WHERE id IN (SELECT id FROM journal_examples WHERE journal_id = ?1)", {id}); !s)
    return s.error();
  if (cluster_created) {
    if (auto s = run("undoing", "DELETE FROM clusters WHERE id = ?1", {cluster_id}); !s) return s.error();
  } else {
    if (auto s = run("undoing", update_cluster_from_journal(), {id, cluster_id}); !s) return s.error();
    if (sqlite3_changes(db.get()) == 0)  // the change removed the cluster
      if (auto s = run("undoing", restore_from_journal(cluster_columns(), "INSERT"), {id}); !s) return s.error();
  }
  if (auto s = run("undoing", restore_from_journal(example_columns(), "INSERT"), {id}); !s) return s.error();
  if (auto s = remove_orphan_skeletons(); !s) return s.error();
  for (const char* table : {"journal_skeletons", "journal_clusters", "journal_examples"})
    if (auto s = run("undoing", fmt::format("DELETE FROM {} WHERE journal_id = ?1", table), {id}); !s) return s.error();
  if (auto s = run("undoing", "DELETE FROM journal WHERE id = ?1", {id}); !s) return s.error();
  return description;
}

Result<std::string> GestureDatabase::undo_last_change() {
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s.error();
  auto description = impl_->journal_undo();
  if (!description) return description.error();
  if (auto s = impl_->commit(transaction, "committing the undo"); !s) return s.error();
  return "undid " + *description;
}

Result<std::vector<std::string>> GestureDatabase::recent_changes() const {
  std::vector<std::string> changes;
  if (impl_->version < 2) return changes;  // a version 1 file (read-only) has no journal
  auto rows = sql::Statement::prepare(impl_->db, "SELECT description FROM journal ORDER BY id DESC");
  if (!rows) return impl_->sql_fail("reading the journal", rows.error().message);
  for (;;) {
    auto row = rows->step();
    if (!row) return impl_->sql_fail("reading the journal", row.error().message);
    if (!*row) break;
    changes.push_back(rows->text(0));
  }
  return changes;
}

Status GestureDatabase::clear_history() {
  sql::Transaction transaction(impl_->db);
  if (auto s = impl_->begin_write(transaction); !s) return s;
  for (const char* table : {"journal_skeletons", "journal_clusters", "journal_examples", "journal"})
    if (auto s = impl_->run("clearing the journal", fmt::format("DELETE FROM {}", table), {}); !s) return s;
  return impl_->commit(transaction, "committing the cleared journal");
}

}  // namespace dx
