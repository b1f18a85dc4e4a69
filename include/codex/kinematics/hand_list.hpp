// The hands codex's programs know, in one list. A program that takes a hand by name (codex-
// synthesize's --hand, the synthesis request's "hand") checks and dispatches the name through
// KnownHands, and the run-file readers are templates over the hand, so a new hand is one entry
// here: its type, with a unique Hand::kName.
#pragma once

#include <codex/error.hpp>
#include <codex/kinematics/allegro_hand.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

namespace codex {

template <typename... Hands>
struct HandList {
  static_assert(sizeof...(Hands) > 0, "codex HandList: name at least one hand");

  static constexpr std::size_t size = sizeof...(Hands);

  // Whether some hand of the list is called `name` (its Hand::kName).
  static bool contains(std::string_view name) { return ((name == Hands::kName) || ...); }

  // The hands' names, comma separated ("leap, allegro"), for messages and help texts.
  static std::string names() {
    std::string out;
    ((out += (out.empty() ? "" : ", ") + std::string(Hands::kName)), ...);
    return out;
  }

  // Calls f(hand) with a default-constructed hand of the type called `name` and returns what f
  // returns (f must return the same type for every hand of the list). Throws codex::Error naming
  // the known hands when none is called `name`.
  template <typename F>
  static decltype(auto) with_hand_named(std::string_view name, F&& f) {
    return dispatch<Hands...>(name, std::forward<F>(f));
  }

 private:
  template <typename First, typename... Rest, typename F>
  static decltype(auto) dispatch(std::string_view name, F&& f) {
    if (name == First::kName) {
      const First hand;
      return std::forward<F>(f)(hand);
    }
    if constexpr (sizeof...(Rest) > 0) {
      return dispatch<Rest...>(name, std::forward<F>(f));
    } else {
      throw Error("no hand is called '" + std::string(name) + "' (the hands: " + names() + ")");
    }
  }
};

// A hand's finger names in finger order, comma separated ("index, middle, ring, thumb"), for
// messages that list what a name may be.
template <typename Hand>
std::string finger_names() {
  std::string out;
  for (int i = 0; i < Hand::kNumFingers; ++i)
    out += (i ? ", " : "") + std::string(Hand::finger_name(static_cast<typename Hand::Finger>(i)));
  return out;
}

// The hands of codex's programs: the LEAP hand (the paper's, the default) and the Allegro hand.
using KnownHands = HandList<LeapHand, AllegroHand>;

}  // namespace codex
