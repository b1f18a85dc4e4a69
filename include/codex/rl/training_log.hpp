// The learning curve of a PPO run, one row per update, kept as CSV (training.csv): what a user plots
// before reading a table.
//
//   TrainingLog        the rows; csv() / write_csv(path) (atomic) / read_csv(path) (strict: the
//                      header, every field a finite number, updates strictly increasing; an error
//                      names the file, line and column), truncate_after(update) for a resumed run
//   LogTrainingCurve   a callback for Ppo::train (codex/callbacks.hpp) that adds a row after every
//                      update and rewrites the file; on each update that is a multiple of
//                      `validate_every` (and on the last planned one) it calls a validation
//                      function, e.g. success of the deterministic policy on validation starts,
//                      and records it (the column is empty otherwise)
//
// Columns: update, episodes (all environments so far), seconds (training wall time so far),
// mean_return (raw return of the episodes that ended during the update's rollout), episodes_ended,
// validation_success (fraction in [0, 1], empty when not measured at this update), entropy,
// approx_kl, clip_fraction, policy_loss, value_loss, explained_variance, learning_rate,
// early_stopped (0/1: the KL target ended the update's epochs early).
#pragma once

#include <codex/atomic_file.hpp>
#include <codex/error.hpp>
#include <codex/io/arguments.hpp>
#include <codex/rl/ppo.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace codex {

struct TrainingLogRow {
  long update = 0, episodes = 0;
  double seconds = 0, mean_return = 0;
  long episodes_ended = 0;
  std::optional<double> validation_success;
  double entropy = 0, approx_kl = 0, clip_fraction = 0, policy_loss = 0, value_loss = 0,
         explained_variance = 0, learning_rate = 0;
  bool early_stopped = false;
};

class TrainingLog {
 public:
  static constexpr std::array<const char*, 14> kColumns = {
      "update",      "episodes",   "seconds",       "mean_return",  "episodes_ended",
      "validation_success",        "entropy",       "approx_kl",    "clip_fraction",
      "policy_loss", "value_loss", "explained_variance", "learning_rate", "early_stopped"};

  // The CSV's first line: the column names, comma-separated.
  static std::string header() {
    std::string h;
    for (std::size_t c = 0; c < kColumns.size(); ++c) h += std::string(c ? "," : "") + kColumns[c];
    return h;
  }

  const std::vector<TrainingLogRow>& rows() const { return rows_; }
  bool empty() const { return rows_.empty(); }

  void add(const TrainingLogRow& row) {
    if (!rows_.empty() && row.update <= rows_.back().update)
      throw Error("TrainingLog: update " + std::to_string(row.update) + " after update " +
                  std::to_string(rows_.back().update) + " (updates must increase)");
    rows_.push_back(row);
  }

  // Drops the rows after `update` (a run resumed from an earlier checkpoint than the file's end).
  void truncate_after(long update) {
    while (!rows_.empty() && rows_.back().update > update) rows_.pop_back();
  }

  std::string csv() const {
    std::ostringstream out;
    out.precision(9);
    out << header() << "\n";
    for (const auto& r : rows_) {
      out << r.update << "," << r.episodes << "," << r.seconds << "," << r.mean_return << ","
          << r.episodes_ended << ",";
      if (r.validation_success) out << *r.validation_success;
      out << "," << r.entropy << "," << r.approx_kl << "," << r.clip_fraction << ","
          << r.policy_loss << "," << r.value_loss << "," << r.explained_variance << ","
          << r.learning_rate << "," << (r.early_stopped ? 1 : 0) << "\n";
    }
    return out.str();
  }

  void write_csv(const std::filesystem::path& path) const { write_file_atomically(path, csv()); }

  static TrainingLog read_csv(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("training log '" + path.string() + "': cannot open");
    TrainingLog log;
    std::string line;
    long line_no = 0;
    const auto where = [&](const char* column) {
      return "training log '" + path.string() + "' line " + std::to_string(line_no) +
             ", column " + column;
    };
    while (std::getline(in, line)) {
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::vector<std::string> fields;
      std::size_t start = 0;
      while (true) {
        const std::size_t comma = line.find(',', start);
        fields.push_back(line.substr(start, comma == std::string::npos ? comma : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      if (line_no == 1) {
        if (line != header())
          throw Error("training log '" + path.string() + "': the header is not '" + header() +
                      "'");
        continue;
      }
      if (line.empty()) continue;
      if (fields.size() != kColumns.size())
        throw Error("training log '" + path.string() + "' line " + std::to_string(line_no) +
                    ": " + std::to_string(fields.size()) + " fields, not " +
                    std::to_string(kColumns.size()));
      const auto number = [&](std::size_t c) {
        return io::parse_number_argument(where(kColumns[c]), fields[c]);
      };
      const auto count = [&](std::size_t c) {
        return static_cast<long>(io::parse_integer_argument(where(kColumns[c]), fields[c], 0));
      };
      TrainingLogRow r;
      r.update = count(0);
      r.episodes = count(1);
      r.seconds = number(2);
      r.mean_return = number(3);
      r.episodes_ended = count(4);
      if (!fields[5].empty()) {
        r.validation_success = io::parse_number_argument(where(kColumns[5]), fields[5], 0, 1);
      }
      r.entropy = number(6);
      r.approx_kl = number(7);
      r.clip_fraction = number(8);
      r.policy_loss = number(9);
      r.value_loss = number(10);
      r.explained_variance = number(11);
      r.learning_rate = number(12);
      r.early_stopped = io::parse_integer_argument(where(kColumns[13]), fields[13], 0, 1) == 1;
      if (!log.rows_.empty() && r.update <= log.rows_.back().update)
        throw Error(where("update") + ": update " + std::to_string(r.update) +
                    " does not follow update " + std::to_string(log.rows_.back().update));
      log.rows_.push_back(r);
    }
    if (line_no == 0) throw Error("training log '" + path.string() + "': empty file");
    return log;
  }

 private:
  std::vector<TrainingLogRow> rows_;
};

// A Ppo::train callback: a row per update, the file rewritten after each. Place it before
// CheckpointEvery, so that a crash between the two leaves the log ahead of the checkpoint (a
// resumed run then truncates the log to the checkpoint's update) rather than behind it.
class LogTrainingCurve {
 public:
  // seconds(): training wall time so far; validate(): the validation success in [0, 1].
  LogTrainingCurve(TrainingLog& log, std::filesystem::path path, std::function<double()> seconds,
                   std::function<double()> validate = {}, long validate_every = 0)
      : log_(&log), path_(std::move(path)), seconds_(std::move(seconds)),
        validate_(std::move(validate)), validate_every_(validate_every) {
    if (validate_ && validate_every_ < 1)
      throw Error("LogTrainingCurve: validate_every must be >= 1 with a validation function");
  }

  template <typename Loop>
  void on_step(Loop& loop, const PpoUpdateStats& s) {
    TrainingLogRow r;
    r.update = s.update;
    r.episodes = static_cast<long>(loop.global_step());
    r.seconds = seconds_ ? seconds_() : 0;
    r.mean_return = s.mean_finished_return();
    r.episodes_ended = static_cast<long>(s.finished_episode_returns.size());
    if (validate_ && (s.update % validate_every_ == 0 ||
                      (s.planned_updates > 0 && s.update == s.planned_updates)))
      r.validation_success = validate_();
    r.entropy = s.entropy;
    r.approx_kl = s.mean_approx_kl;
    r.clip_fraction = s.mean_clip_fraction;
    r.policy_loss = s.mean_policy_loss;
    r.value_loss = s.mean_value_loss;
    r.explained_variance = std::isfinite(s.explained_variance) ? s.explained_variance : 0;
    r.learning_rate = s.learning_rate;
    r.early_stopped = s.early_stopped;
    log_->truncate_after(r.update - 1);
    log_->add(r);
    log_->write_csv(path_);
  }

 private:
  TrainingLog* log_;
  std::filesystem::path path_;
  std::function<double()> seconds_, validate_;
  long validate_every_;
};

}  // namespace codex
