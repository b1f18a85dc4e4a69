// VLM-CEM's parts over the chat client: a Scorer that shows the VLM renders of each candidate goal
// pose and asks for a score, and a Proposer that shows it the scored history and asks for K new
// poses. Both satisfy codex's cem concepts, so cross_entropy_search runs them like any other.
//
// Prompts are text files the user can edit, with placeholders filled in per call:
//   {description} the task's description        {target} the target's name
//   {p_tgt}       the target point (world)       {pose}   the candidate (position, rpy_deg)
//   {history}     scored poses, best first       {count}  how many poses to propose
// Images come from a PoseImager: any function from a pose to PNG views (MuJoCo renders in
// codex-demo; anything in tests).
#pragma once

#include "chat_client.hpp"
#include "vlm_reply.hpp"

#include <codex/cem/search.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <sstream>

namespace codex::vlm {

using PoseImager = std::function<std::vector<std::string>(const Pose& T_world_object)>;

inline std::string read_prompt(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw VlmError("cannot read the prompt file '" + path.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string fill(std::string text,
                        const std::vector<std::pair<std::string, std::string>>& values) {
  for (const auto& [key, value] : values) {
    const std::string tag = "{" + key + "}";
    for (auto at = text.find(tag); at != std::string::npos; at = text.find(tag, at + value.size()))
      text.replace(at, tag.size(), value);
  }
  return text;
}

inline Vector3 rpy_deg_of(const Matrix3& R) {
  // Inverse of R = Rz(yaw) Ry(pitch) Rx(roll).
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2)), yaw = std::atan2(R(1, 0), R(0, 0));
  return Vector3(roll, pitch, yaw) * 180.0 / std::numbers::pi;
}

inline std::string describe_pose(const Pose& T) {
  std::ostringstream o;
  o.precision(3);
  o << std::fixed;
  const Vector3 p = T.translation(), r = rpy_deg_of(T.linear());
  o << "position [" << p.x() << ", " << p.y() << ", " << p.z() << "] m, rpy_deg [" << r.x() << ", "
    << r.y() << ", " << r.z() << "]";
  return o.str();
}

struct VlmTaskText {
  std::string description, target;
  Vector3 p_tgt = Vector3::Zero();
};

inline std::vector<std::pair<std::string, std::string>> task_values(const VlmTaskText& t) {
  std::ostringstream p;
  p.precision(3);
  p << std::fixed << "[" << t.p_tgt.x() << ", " << t.p_tgt.y() << ", " << t.p_tgt.z() << "]";
  return {{"description", t.description}, {"target", t.target}, {"p_tgt", p.str()}};
}

// Scores on [0, 10]; a reply that cannot be read fails that candidate with the reason. The renders
// are made on the calling thread (a GL context is bound to one thread), then the requests of a
// batch run concurrently up to the client's limit.
class VlmPoseScorer {
 public:
  VlmPoseScorer(ChatClient& client, VlmTaskText task, PoseImager imager, std::string prompt)
      : client_(&client),
        task_(std::move(task)),
        imager_(std::move(imager)),
        prompt_(std::move(prompt)) {}

  // A check run before a pose is rendered or sent: a pose it gives a reason for fails with that
  // reason and costs no request (codex-demo refuses poses that put the object into the table).
  using PoseCheck = std::function<std::optional<std::string>(const Pose& T_world_object)>;
  void set_pose_check(PoseCheck check) { check_ = std::move(check); }

  std::vector<Score> score(std::span<const Pose> batch) {
    std::vector<json> requests;
    std::vector<std::optional<std::string>> refused(batch.size());
    for (std::size_t i = 0; i < batch.size(); ++i) {
      const Pose& T = batch[i];
      if (check_) refused[i] = check_(T);
      if (refused[i]) {
        requests.emplace_back();
        continue;
      }
      auto values = task_values(task_);
      values.push_back({"pose", describe_pose(T)});
      json parts = json::array({text_part(fill(prompt_, values))});
      for (const std::string& png : imager_(T)) parts.push_back(png_part(png));
      requests.push_back(std::move(parts));
    }
    std::vector<std::future<Score>> pending;
    for (std::size_t i = 0; i < requests.size(); ++i) {
      if (refused[i]) {
        std::promise<Score> p;
        p.set_value(Score::failed(*refused[i]));
        pending.push_back(p.get_future());
        continue;
      }
      auto& parts = requests[i];
      pending.push_back(std::async(std::launch::async, [this, &parts] {
        try {
          const ChatReply reply = client_->complete(parts);
          const ParsedScore s = parse_score_reply(reply.content);
          return s.score ? Score::of(*s.score) : Score::failed("VLM reply: " + s.failure);
        } catch (const VlmError& e) {
          return Score::failed(e.what());
        }
      }));
    }
    std::vector<Score> out;
    for (auto& f : pending) out.push_back(f.get());
    return out;
  }
  bool concurrent() const { return false; }

 private:
  ChatClient* client_;
  VlmTaskText task_;
  PoseImager imager_;
  std::string prompt_;
  PoseCheck check_;
};

// Asks for `count` poses given the history (best first, at most history_shown entries, failures
// with their reasons). Entries it cannot use, and a reply it cannot read, are replaced by Gaussian
// perturbations of the best pose so far (fallback_std: 3 translation m, 3 rotation rad), so the
// search always gets `count` candidates; the reasons are kept in last_failures().
class VlmPoseProposer {
 public:
  VlmPoseProposer(ChatClient& client, VlmTaskText task, std::string prompt, Vector3 scene_centre,
                  double scene_radius_m = 1.0)
      : client_(&client),
        task_(std::move(task)),
        prompt_(std::move(prompt)),
        centre_(scene_centre),
        radius_(scene_radius_m) {}

  int history_shown = 12;
  double fallback_translation_std_m = 0.02, fallback_rotation_std_rad = 0.15;

  std::vector<Pose> propose(const History<Pose>& history, int count, Rng& gen) {
    last_failures_.clear();
    std::vector<const ScoredCandidate<Pose>*> sorted;
    for (const auto& h : history) sorted.push_back(&h);
    std::stable_sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) {
      const double va = a->ok() ? a->score.value : -1e300, vb = b->ok() ? b->score.value : -1e300;
      return va > vb;
    });
    std::ostringstream text;
    for (std::size_t i = 0; i < sorted.size() && static_cast<int>(i) < history_shown; ++i) {
      text << "- " << describe_pose(sorted[i]->candidate) << ": ";
      if (sorted[i]->ok())
        text << "score " << sorted[i]->score.value << "\n";
      else
        text << "failed (" << sorted[i]->score.failure << ")\n";
    }
    auto values = task_values(task_);
    values.push_back({"history", text.str()});
    values.push_back({"count", std::to_string(count)});
    std::vector<Pose> out;
    try {
      const ChatReply reply = client_->complete(json::array({text_part(fill(prompt_, values))}));
      ParsedPoses parsed = parse_pose_proposals(reply.content, centre_, radius_);
      last_failures_ = parsed.failures;
      for (const Pose& p : parsed.poses)
        if (static_cast<int>(out.size()) < count) out.push_back(p);
    } catch (const VlmError& e) {
      last_failures_.push_back(e.what());
    }
    const Pose best = sorted.empty() ? Pose::Identity() : sorted.front()->candidate;
    std::normal_distribution<double> n(0.0, 1.0);
    while (static_cast<int>(out.size()) < count) {
      const Vector3 dt = fallback_translation_std_m * Vector3(n(gen), n(gen), n(gen));
      const Vector3 dr = fallback_rotation_std_rad * Vector3(n(gen), n(gen), n(gen));
      Pose p = best;
      p.translation() += dt;
      p.linear() = best.linear() * so3_exp(dr);
      out.push_back(p);
      ++fallbacks_;
    }
    return out;
  }

  const std::vector<std::string>& last_failures() const { return last_failures_; }
  int fallbacks() const { return fallbacks_; }

 private:
  ChatClient* client_;
  VlmTaskText task_;
  std::string prompt_;
  Vector3 centre_;
  double radius_;
  std::vector<std::string> last_failures_;
  int fallbacks_ = 0;
};

}  // namespace codex::vlm
