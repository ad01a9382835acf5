#include "compute/landmark_stages/tips_and_webs.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "compute/envelope_dips.h"
#include "compute/frame.h"
#include "compute/moments.h"
#include "core/huge_pages.h"
#include "compute/landmark_stages/contact_web.h"
#include "compute/landmark_stages/fused_thumb.h"
#include "compute/landmark_stages/pinch.h"
#include "compute/landmark_stages/soft_peak.h"
#include "compute/merge_tree.h"
#include "compute/peaks.h"

namespace handrig::stages {

namespace {

// The radius of finger k's distal part: the vertices within 15 mm of its tip nearer to it than to
// any other tip, as the root of their two smaller variances (a tube of radius r gives r^2/2 each).
// 0 where too few vertices. A thumb is about a third wider than a little finger in any pose.
double DistalRadius(std::span<const float> framed, const std::array<dvec3, 5>& tips, int k) {
  constexpr double kRadiusMm = 15.0;
  double s[10] = {};
  for (uint32_t v : TipCell(framed, tips, static_cast<size_t>(k), kRadiusMm)) AddToMomentSums(s, Framed(framed, v));
  if (s[0] < 20) return 0;
  const PrincipalAxes pa = PrincipalAxesOf(MomentsFromSums(s));
  return std::sqrt(pa.sigma[1] * pa.sigma[1] + pa.sigma[2] * pa.sigma[2]);
}

}  // namespace

JobCheck TipsAndWebsJob::Validate() const {
  const size_t n = framed.size() / 3;
  if (JobCheck c = CheckPositions("framed", framed); !c) return c;
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + ", not whole triangles"};
  if (!norms.empty() && norms.size() != n) {
    return {"norms: " + std::to_string(norms.size()) + " for " + std::to_string(n) + " vertices"};
  }
  if (!strategy) return {"strategy: none"};
  if (strategy->surface_extrema && !indices.empty() && norms.size() != n) {
    return {"norms: none, and the surface extrema need them"};
  }
  if (envelope.empty()) return {"envelope: empty"};
  if (envelope_vertex.size() != envelope.size()) {
    return {"envelope_vertex: " + std::to_string(envelope_vertex.size()) + " for " + std::to_string(envelope.size()) + " bins"};
  }
  if (!(key_max > key_min)) {
    return {"key range: [" + std::to_string(key_min) + ", " + std::to_string(key_max) + "] is not increasing"};
  }
  if (!output) return {"output: none"};
  return {};
}

void TipsAndWebsJob::Run() const {
  TipsAndWebsOutput& result = *output;
  auto note = [&](const std::string& s) {
    if (notes) notes->push_back(s);
  };
  auto P = [&](uint32_t v) { return Framed(framed, v); };
  auto Key = [&](const dvec3& q) { return key == EnvelopeKey::X ? q.x : std::atan2(q.x - origin.x, q.z - origin.z); };
  const bool angle_key = key == EnvelopeKey::Angle;
  FillEnvelopeDips(envelope);
  const std::span<const float> env = envelope;
  const size_t bins = env.size();
  const double bin_width = (key_max - key_min) / bins;
  std::vector<uint8_t> ok(bins);
  for (size_t b = 0; b < bins; ++b) ok[b] = env[b] >= 0;
  double typical = 0;
  {
    std::vector<float> v;
    for (size_t b = 0; b < bins; ++b) {
      if (ok[b]) v.push_back(env[b]);
    }
    if (v.size() < 20) throw HandError("the Hand boundary is empty: nothing distal of the wrist");
    std::nth_element(v.begin(), v.begin() + v.size() * 3 / 4, v.end());
    typical = v[v.size() * 3 / 4];
  }
  auto bin_of_key = [&](double key) {
    return static_cast<uint32_t>(std::clamp((key - key_min) / bin_width, 0.0, static_cast<double>(bins - 1)));
  };
  // Paper step 1.4 on the Hand boundary: extrema, made robust by ~1 mm smoothing and prominence.
  const double sigma_key = angle_key ? 1.0 / typical : 1.0;
  const int reach = std::max(2, static_cast<int>(2.0 * sigma_key / bin_width));
  std::vector<uint8_t> smooth_ok;
  const std::vector<float> smooth = SmoothMissing(env, ok, static_cast<float>(std::max(1.0, sigma_key / bin_width)), false, &smooth_ok);
  auto boundary_fingers = [&](std::vector<Peak>* out) {
    const double min_prominence = std::max(4.0, 0.03 * typical);
    // Default mode: fingers point away from the wrist, within 110 degrees of +z as seen from the
    // origin; behind that lie the palm's sides and the wrist section, whose cut edge makes a peak.
    const double max_angle = 110.0 * kPi / 180.0;
    for (const Peak& p : FindPeaks(smooth, smooth_ok, false)) {
      const double key = key_min + (p.index + 0.5) * bin_width;
      if (angle_key && std::abs(key) > max_angle) continue;
      if (p.prominence >= min_prominence) out->push_back(p);
    }
    for (size_t k = 0; k < std::min<size_t>(out->size(), 8); ++k) {
      spdlog::debug("boundary peak {}: bin {} key {:.3f} norm {:.1f} prominence {:.1f}", k, (*out)[k].index,
                    key_min + ((*out)[k].index + 0.5) * bin_width, (*out)[k].value, (*out)[k].prominence);
    }
  };
  auto not_a_hand = [&](size_t found, const char* what) {
    const std::string n = std::to_string(found) + " finger-like protrusion" + (found == 1 ? "" : "s");
    if (found < 5) {
      throw HandError(std::string("this does not look like a hand: ") + what + " shows " + n +
                      " where a hand has 5 fingertips" +
                      strategy->few_tips_advice);
    }
    throw HandError(std::string("this does not look like one hand: ") + what + " shows " + n +
                    " of similar size (two hands, or a hand holding something?)");
  };

  std::array<uint32_t, 5> tip_v{};
  std::array<std::vector<uint32_t>, 5> free_part;  // per boundary position (fingers that touch)
  std::array<uint32_t, 4> root_v{};
  std::array<bool, 4> root_found{};
  bool tips_found = false;
  int fused_end = -1;  // the row's end (0 or 4) where a thumb fused along the index was found
  uint32_t fused_contact = UINT32_MAX;  // its seam with the index at its tip
  int pinch_end = -1;  // the row's end (0 or 4) where the thumb's and index's tips touch (a pinch)
  Pinch pinch;

  // Default mode: tips and webs on the surface itself. Sweeping the Hand norm down, fingertips
  // are born as the most persistent maxima and webs are the saddles where two fingers' components
  // merge: the paper's extrema, on the mesh's own connectivity, so fingers that lean over or lie
  // against a neighbour's web in any projection keep their web.
  if (strategy->surface_extrema && !indices.empty()) {
    auto tm = std::chrono::steady_clock::now();
    HugeVector<uint8_t> include(norms.size());
    float top = 0;
    for (size_t i = 0; i < include.size(); ++i) {
      include[i] = framed[3 * i + 2] >= wrist_z;
      if (include[i]) top = std::max(top, norms[i]);
    }
    MergeTree tree;
    MergeTreeJob job{norms, indices, 0.25f * top, include, &tree};
    job.Run();
    // Fingers spread apart merge at their webs, tens of mm below the tips; fingers in contact
    // (fused in the scan) merge where they touch, a few mm below the lower tip. Noise and skin
    // relief make maxima of well under 1 mm. So maxima down to 2 mm count, and a weak fifth
    // tip (below the floor a spread finger clears) must stand well clear of the sixth.
    const double spread_persistence = std::max(6.0, 0.04 * top);
    const double min_persistence = std::max(2.0, 0.012 * top);
    const double max_angle = 110.0 * kPi / 180.0;
    std::vector<std::pair<float, uint32_t>> candidates;
    // A component of the surface with well under 1 % of the hand's vertices (a bubble fused in
    // between touching fingers, a fragment floating beside the scan) is debris, not a finger.
    const uint32_t min_component = std::max<uint32_t>(50, tree.swept / 200);
    size_t debris = 0;
    for (size_t k = 0; k < tree.maxima.size(); ++k) {
      if (tree.final_size[k] > 0 && tree.final_size[k] < min_component) {
        ++debris;
        continue;
      }
      if (tree.persistence[k] < min_persistence) continue;
      if (std::abs(Key(P(tree.maxima[k]))) > max_angle) continue;
      candidates.emplace_back(tree.persistence[k], tree.maxima[k]);
    }
    std::sort(candidates.begin(), candidates.end(), std::greater<>());
    if (debris > 0) note(std::to_string(debris) + " small separate piece" + (debris == 1 ? "" : "s") + " of surface (debris) left out of the fingertips");
    if (spdlog::should_log(spdlog::level::trace)) {
      std::vector<std::pair<float, uint32_t>> all;
      for (size_t k = 0; k < tree.maxima.size(); ++k) {
        if (tree.persistence[k] >= 0.5f) all.emplace_back(tree.persistence[k], tree.maxima[k]);
      }
      std::sort(all.begin(), all.end(), std::greater<>());
      for (size_t k = 0; k < std::min<size_t>(all.size(), 12); ++k) {
        const dvec3 q = P(all[k].second);
        spdlog::trace("any maximum {}: key {:.3f} norm {:.1f} persistence {:.2f} at {:.1f} {:.1f} {:.1f}", k, Key(q),
                      norms[all[k].second], std::min(all[k].first, 1e9f), q.x, q.y, q.z);
      }
    }
    for (size_t k = 0; k < std::min<size_t>(candidates.size(), 8); ++k) {
      spdlog::debug("surface maximum {}: key {:.3f} norm {:.1f} persistence {:.1f}", k, Key(P(candidates[k].second)),
                    norms[candidates[k].second], std::min(candidates[k].first, 1e9f));
    }
    // Four tips: a thumb fused along the index shows none (its tip merges into the index within
    // a millimetre of its Hand norm). Where one end finger's sections grow by a thumb's below its
    // tip and the other's do not, that is the thumb (compute/landmark_stages/fused_thumb.cpp).
    std::vector<uint32_t> chosen;
    FusedThumb fused;
    if (candidates.size() == 4) {
      std::vector<uint32_t> four;
      for (int k = 0; k < 4; ++k) four.push_back(candidates[k].second);
      std::sort(four.begin(), four.end(), [&](uint32_t a, uint32_t b) { return Key(P(a)) < Key(P(b)); });
      const auto merges4 = MergesBetween(tree, four);
      // An end finger of the row (side 0: the first, 1: the last), its neighbour, the Hand norm
      // down to which its part is followed (just above where it joins the neighbour) and the
      // other tips, which that part must not reach.
      auto end_finger = [&](int side, int* e, int* nb, float* floor, std::vector<uint32_t>* others) {
        *e = side == 0 ? 0 : 3;
        *nb = side == 0 ? 1 : 2;
        *floor = 0.25f * top;
        for (const ChosenMerge& m : merges4) {
          const uint32_t a = 1u << *e, b = 1u << *nb;
          if (((m.left & a) && (m.right & b)) || ((m.left & b) && (m.right & a))) *floor = std::max(*floor, norms[m.saddle] + 0.1f);
        }
        others->clear();
        for (int g = 0; g < 4; ++g) {
          if (g != *e) others->push_back(four[g]);
        }
      };
      int found = 0, end = -1;
      FusedThumb hit;
      for (int side = 0; side < 2; ++side) {
        int e = 0, nb = 0;
        float floor = 0;
        std::vector<uint32_t> others;
        end_finger(side, &e, &nb, &floor, &others);
        const FusedThumb ft = FindFusedThumb(framed, indices, norms,
                                             {.end_tip = four[e], .other_tips = others, .floor = floor, .origin = origin, .hand_scale_mm = top});
        if (ft.tip == UINT32_MAX) continue;
        ++found;
        hit = ft;
        end = side == 0 ? 0 : 4;
      }
      // No thumb along an end finger: a pinch, the thumb's tip pressed against the index's, the
      // two fused into one pad at the row's end, shows two fingers' sections below the pad
      // (pinch.cpp). Exactly one end of the row may show it.
      std::string pinch_why;
      if (found == 0) {
        int pinches = 0;
        for (int side = 0; side < 2; ++side) {
          int e = 0, nb = 0;
          float floor = 0;
          std::vector<uint32_t> others;
          end_finger(side, &e, &nb, &floor, &others);
          const Pinch p = FindPinch(framed, indices, norms,
                                    {.end_tip = four[e], .neighbour_tip = four[nb], .other_tips = others, .floor = floor,
                                     .origin = origin, .hand_scale_mm = top});
          if (!p.why_not.empty()) pinch_why = p.why_not;
          if (!p.found) continue;
          ++pinches;
          pinch = p;
          pinch_end = side == 0 ? 0 : 4;
        }
        if (pinches != 1) {
          pinch_end = -1;
          if (pinches == 0 && !pinch_why.empty()) {
            throw HandError(std::string("this does not look like a hand: the surface shows 4 finger-like protrusions where a hand has 5 fingertips, "
                                        "and ") + pinch_why + strategy->few_tips_advice);
          }
          not_a_hand(candidates.size(), "the surface");
        }
        // The five, the thumb at its end: the pad's maximum stands for the index (its merges with
        // the middle finger are the pad's), the thumb's tip vertex beside it.
        chosen = four;
        if (pinch_end == 0) chosen.insert(chosen.begin(), pinch.thumb_tip_vertex);
        else chosen.push_back(pinch.thumb_tip_vertex);
      } else {
        // Exactly one end of the row shows it; then chosen holds the five, the thumb at its end.
        if (found != 1) not_a_hand(candidates.size(), "the surface");
        fused = hit;
        fused_end = end;
        fused_contact = hit.contact;
        chosen = four;
        if (end == 0) chosen.insert(chosen.begin(), hit.tip);
        else chosen.push_back(hit.tip);
      }
    } else {
      if (candidates.size() < 5) not_a_hand(candidates.size(), "the surface");
      if (candidates.size() > 5 && candidates[4].first < spread_persistence && candidates[5].first > 0.5 * candidates[4].first) {
        throw HandError("the fingertips are ambiguous: the fifth most distinct tip (" +
                        std::to_string(int(std::lround(candidates[4].first))) + " mm above where it joins a neighbour) " +
                        "is not clearly more distinct than the sixth (" +
                        std::to_string(int(std::lround(candidates[5].first))) + " mm)" + strategy->few_tips_advice);
      }
      if (candidates.size() > 5 && candidates[5].first > 0.5 * std::min(candidates[4].first, 1e9f) &&
          candidates[5].first > 15.0) {
        not_a_hand(candidates.size(), "the surface");
      }
      for (int k = 0; k < 5; ++k) chosen.push_back(candidates[k].second);
      std::sort(chosen.begin(), chosen.end(), [&](uint32_t a, uint32_t b) { return Key(P(a)) < Key(P(b)); });
    }
    for (int f = 0; f < 5; ++f) tip_v[f] = chosen[f];
    tips_found = true;
    const auto merges = MergesBetween(tree, chosen);
    double band_mm = -1;  // half-width of a section band: computed when a contact needs it
    std::array<bool, 4> web_below_contact{};  // per pair: a contact whose web was found below it
    constexpr double kMinFreePartMm = 12.0;     // a finger's part above a contact that gives its axis
    for (int f = 0; f < 4; ++f) {
      const uint32_t a = 1u << f, b = 1u << (f + 1);
      for (const ChosenMerge& m : merges) {
        if (((m.left & a) && (m.right & b)) || ((m.left & b) && (m.right & a))) {
          root_v[f] = m.saddle;
          root_found[f] = true;
          break;
        }
      }
      // A saddle this close below the lower tip is a contact, not a web: fingers that touch merge
      // where they touch, and a web lies a free finger's length below (more for the fingers at
      // either end of the row). The section between the two fingers then shows where the web is
      // (a slot or a thin seam below the contact, then the palm). Farther down a saddle is taken
      // as the web: long webs (membranes between spread fingers) read as seams too.
      if (!root_found[f]) continue;
      const double drop = std::min(norms[chosen[f]], norms[chosen[f + 1]]) - norms[root_v[f]];
      const double free_length = (f == 0 || f == 3 ? 0.2 : 0.15) * top;
      if (drop >= free_length) continue;
      if (band_mm < 0) band_mm = 0.75 * MeanEdgeLength(framed, indices, 1.0, 0);
      // The free part above the contact of a finger at the row's end (a thumb laid along the
      // index, a little finger against the ring): its own distal axis, unbent by the neighbour it
      // lies against, for its outer root; where it is the shorter one and long enough for an axis.
      {
        const int k = norms[chosen[f]] < norms[chosen[f + 1]] ? f : f + 1;
        if ((k == 0 || k == 4) && drop >= kMinFreePartMm && free_part[k].empty()) {
          free_part[k] = FreePartAbove(framed, indices, norms, chosen[k], norms[root_v[f]] + 0.5f, 1.5 * drop + 20.0, chosen);
        }
      }
      ContactWebQuery query;
      for (int g = 0; g < 5; ++g) query.tips[g] = chosen[g];
      query.a = f;
      query.b = f + 1;
      query.contact = root_v[f];
      query.origin = origin;
      query.hand_scale_mm = top;
      query.band_mm = std::max(0.3, band_mm);
      const uint32_t web = WebBelowContact(framed, query);
      spdlog::debug("fingers {}-{} merge {:.1f} mm below the lower tip (a web lies {:.0f} or more): web below the contact {}",
                    f, f + 1, drop, free_length, web == UINT32_MAX ? std::string("not found") : fmt::format("{:.1f} mm lower", norms[root_v[f]] - norms[web]));
      if (web != UINT32_MAX) {
        root_v[f] = web;
        web_below_contact[f] = true;
        note("two fingers touch: their web was taken below the contact, where the section between them meets the palm");
      } else {
        note("two fingers touch down to the palm: their web is the contact's (no slot between them)");
      }
    }
    // The fused thumb's web: below its contact with the index, as for fingers that touch (the
    // seam test: without a web below the seam it is no thumb, and the hand is refused as before).
    // The web below a contact of the row's end finger f with its neighbour, across the two from
    // `from` to `to` (the fused thumb and the pinch: their tips give no direction across).
    auto web_below = [&](int f, uint32_t contact, const dvec3& from, const dvec3& to) {
      if (band_mm < 0) band_mm = 0.75 * MeanEdgeLength(framed, indices, 1.0, 0);
      ContactWebQuery query;
      for (int g = 0; g < 5; ++g) query.tips[g] = chosen[g];
      query.a = f;
      query.b = f + 1;
      query.contact = contact;
      query.origin = origin;
      query.hand_scale_mm = top;
      query.band_mm = std::max(0.3, band_mm);
      query.across_from = from;
      query.across_to = to;
      query.across_points = true;
      return WebBelowContact(framed, query);
    };
    if (fused_end >= 0) {
      const int f = fused_end == 0 ? 0 : 3;
      // Across the two from the thumb's tip to the finger's centre level with it: the index's own
      // tip lies far distal of the thumb's, so the two tips give no direction across.
      const uint32_t web = fused_end == 0 ? web_below(f, fused.contact, P(fused.tip), fused.finger_centre)
                                          : web_below(f, fused.contact, fused.finger_centre, P(fused.tip));
      spdlog::debug("fused thumb: web below its contact {}", web == UINT32_MAX ? std::string("not found") : fmt::format("{:.1f} mm lower", norms[fused.contact] - norms[web]));
      if (web == UINT32_MAX) not_a_hand(4, "the surface");
      root_v[f] = web;
      root_found[f] = true;
      web_below_contact[f] = true;
      note("the thumb lies along the index with its tip fused to it: found where the index's sections grow by the thumb's, its web below the contact");
    }
    // The pinch's web between thumb and index: below the pad, where the plane between the two
    // fingers (through their contact, across from the thumb's section below the pad to the
    // index's) crosses the loop's hole (air) and then the web (the contact test above). Without
    // it the loop is not a thumb and index, and the hand is refused.
    if (pinch_end >= 0) {
      const int f = pinch_end == 0 ? 0 : 3;
      const uint32_t web = pinch_end == 0 ? web_below(f, pinch.contact, pinch.thumb_centre, pinch.index_centre)
                                          : web_below(f, pinch.contact, pinch.index_centre, pinch.thumb_centre);
      spdlog::debug("pinch: web below the pad {}", web == UINT32_MAX ? std::string("not found") : fmt::format("{:.1f} mm lower", norms[pinch.contact] - norms[web]));
      if (web == UINT32_MAX) {
        throw HandError(std::string("this does not look like a hand: the surface shows 4 finger-like protrusions where a hand has 5 fingertips; "
                                    "one splits into two fingers below its tip, as a pinch's thumb and index do, but the plane between them "
                                    "shows no web below their contact") + strategy->few_tips_advice);
      }
      root_v[f] = web;
      root_found[f] = true;
      web_below_contact[f] = true;
      note("thumb and index touch at their tips (a pinch): found where one tip's sections split into two fingers below it; "
           "both tips taken where the thumb's centre line leaves their fused pad, their web below it, the index's joints along "
           "its own centre line by the hand's proportions");
    }
    // A weak tip (less distinct than a spread finger's) is a finger pressed against a neighbour
    // only where the seam between them ends at a web; otherwise it is a bump on a curled finger
    // (a knuckle), and the hand's real tip is not on the surface as a maximum.
    for (int k = 0; k < 5; ++k) {
      float persistence = 0;
      for (const auto& c : candidates) {
        if (c.second == chosen[k]) persistence = c.first;
      }
      if (persistence >= spread_persistence) continue;
      if ((k > 0 && web_below_contact[k - 1]) || (k < 4 && web_below_contact[k])) continue;
      throw HandError("one of the five most distinct tips (" + std::to_string(int(std::lround(persistence))) +
                      " mm above where it joins the hand) is not a fingertip: no seam to a neighbour ends at a web, "
                      "so it is a bump (a curled finger's knuckle?)" + strategy->few_tips_advice);
    }
    result.surface_extrema_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tm).count();
  }

  // The paper's way (and the fallback for point clouds): the Hand boundary's extrema.
  std::array<uint32_t, 5> tip_bins{};
  if (!tips_found) {
    std::vector<Peak> fingers;
    boundary_fingers(&fingers);
    if (fingers.size() < 5) not_a_hand(fingers.size(), "the Hand boundary");
    if (fingers.size() > 5 && fingers[5].prominence > 0.5 * fingers[4].prominence && fingers[5].prominence > 12.0) {
      not_a_hand(fingers.size(), "the Hand boundary");
    }
    fingers.resize(5);
    std::sort(fingers.begin(), fingers.end(), [](const Peak& a, const Peak& b) { return a.index < b.index; });
    for (int f = 0; f < 5; ++f) {
      // The vertex with the largest Hand norm near the smoothed peak.
      int best = -1;
      for (int b = static_cast<int>(fingers[f].index) - reach; b <= static_cast<int>(fingers[f].index) + reach; ++b) {
        if (b >= 0 && b < static_cast<int>(bins) && ok[b] && (best < 0 || env[b] > env[best])) best = b;
      }
      tip_bins[f] = static_cast<uint32_t>(best);
      tip_v[f] = envelope_vertex[best];
    }
  } else {
    for (int f = 0; f < 5; ++f) tip_bins[f] = bin_of_key(Key(P(tip_v[f])));
  }
  // Roots the surface did not give: the lowest point of the Hand boundary between neighbouring tips.
  std::array<uint32_t, 4> root_bins{};
  for (int f = 0; f < 4; ++f) {
    if (root_found[f]) {
      root_bins[f] = bin_of_key(Key(P(root_v[f])));
      continue;
    }
    const size_t b = ArgMinBetween(smooth, smooth_ok, std::min(tip_bins[f], tip_bins[f + 1]),
                                   std::max(tip_bins[f], tip_bins[f + 1]), false);
    if (b == SIZE_MAX) throw HandError("no Hand boundary between two fingertips");
    size_t best = b;
    for (int k = -reach; k <= reach; ++k) {
      const long j = static_cast<long>(b) + k;
      if (j >= 0 && j < static_cast<long>(bins) && ok[j] && env[j] < env[best]) best = static_cast<size_t>(j);
    }
    root_bins[f] = static_cast<uint32_t>(best);
    root_v[f] = envelope_vertex[best];
    if (tips_found) note("a finger web was taken from the Hand boundary: the surface did not separate those fingers");
  }

  // Which end is the thumb: the wider gap to its neighbour, the deeper (lower) web, the wider
  // distal part and the lower tip. The thumb's tip reaches about the index PIP, the little
  // finger's the middle DIP, and the thumb is the wider, whether it is spread or laid along the
  // palm (then its gap and web say little).
  auto key_of = [&](uint32_t v) { return Key(P(v)); };
  const double gap0 = std::abs(key_of(tip_v[1]) - key_of(tip_v[0]));
  const double gap4 = std::abs(key_of(tip_v[4]) - key_of(tip_v[3]));
  const double web0 = glm::length(P(root_v[0]) - origin), web3 = glm::length(P(root_v[3]) - origin);
  const double gap_scale = std::max(1e-9, 0.5 * (gap0 + gap4));
  const double tip0 = glm::length(P(tip_v[0]) - origin), tip4 = glm::length(P(tip_v[4]) - origin);
  std::array<dvec3, 5> tip_at;
  for (int k = 0; k < 5; ++k) tip_at[k] = P(tip_v[k]);
  const double width0 = DistalRadius(framed, tip_at, 0), width4 = DistalRadius(framed, tip_at, 4);
  const double width_term = width0 > 0 && width4 > 0 ? std::log(width0 / width4) / 0.1 : 0.0;
  // Half weight for the tips: a curled little finger's knuckle lies lower than its tip would.
  const double score0 = (gap0 - gap4) / gap_scale + (web3 - web0) / (0.1 * typical) + width_term +
                        0.5 * (tip4 - tip0) / (0.1 * typical);
  spdlog::debug("thumb side: tip gaps {:.3f} {:.3f}, webs {:.1f} {:.1f}, tips {:.1f} {:.1f} mm from the origin, radii {:.1f} {:.1f}: score {:.2f}",
                gap0, gap4, web0, web3, tip0, tip4, width0, width4, score0);
  // A fused thumb was found at its end of the row by the sections (its tip's key lies within
  // the index's, so the gap says nothing).
  const int known_end = fused_end >= 0 ? fused_end : pinch_end;
  const bool thumb_first = known_end >= 0 ? known_end == 0 : score0 >= 0;
  if (known_end < 0 && std::abs(score0) < 0.3) note("the thumb was told from the little finger by a small margin");

  // Outer roots (paper step 1.5): as many boundary samples beyond the tip as from the inner
  // root to the tip.
  auto outer_bin = [&](uint32_t root_bin, uint32_t tip_bin) {
    const int dir = tip_bin > root_bin ? 1 : -1;
    int count = 0;
    for (int b = static_cast<int>(root_bin); b != static_cast<int>(tip_bin); b += dir) count += ok[b] ? 1 : 0;
    int b = static_cast<int>(tip_bin), steps = 0, last_ok = b;
    while (steps < count) {
      b += dir;
      if (b < 0 || b >= static_cast<int>(bins)) break;
      if (ok[b]) {
        ++steps;
        last_ok = b;
      }
    }
    if (steps < count) note("an outer finger root ran off the end of the Hand boundary and was clamped");
    return static_cast<uint32_t>(last_ok);
  };
  const uint32_t outer_first = outer_bin(root_bins[0], tip_bins[0]);
  const uint32_t outer_last = outer_bin(root_bins[3], tip_bins[4]);

  // Store thumb..little, each finger's roots radial (thumb) side first.
  std::array<uint32_t, 5> order{};
  for (int i = 0; i < 5; ++i) order[i] = thumb_first ? i : 4 - i;
  const uint32_t first_outer_v = envelope_vertex[outer_first], last_outer_v = envelope_vertex[outer_last];
  result.fused_thumb_contact = fused_end >= 0 ? fused_contact : UINT32_MAX;
  result.pinch_contact = pinch_end >= 0 ? pinch.contact : UINT32_MAX;
  result.pinch_index_line = pinch_end >= 0 ? pinch.index_line : std::vector<dvec3>();
  for (int f = 0; f < 5; ++f) {
    const int k = static_cast<int>(order[f]);  // boundary position of finger f
    result.tips[f] = tip_v[k];
    result.free_parts[f] = std::move(free_part[k]);
    // Roots on the boundary at positions k-1|k (left) and k|k+1 (right); outer ones at the ends.
    const uint32_t left = k == 0 ? first_outer_v : root_v[k - 1];
    const uint32_t right = k == 4 ? last_outer_v : root_v[k];
    // Radial side = towards the thumb = towards boundary position order[0].
    result.roots[f] = thumb_first ? std::array<uint32_t, 2>{left, right} : std::array<uint32_t, 2>{right, left};
    result.tip_points[f] = P(result.tips[f]);
  }
  if (pinch_end >= 0) {
    result.tips[0] = pinch.thumb_tip_vertex;
    result.tips[1] = pinch.index_tip_vertex;
    result.tip_points[0] = pinch.thumb_tip;
    result.tip_points[1] = pinch.index_tip;
  }
  if (strategy->soft_tips && !norms.empty()) {
    // Each tip as the soft peak of the Hand norm about its vertex, on the sphere of the peak's
    // norm about the origin: the vertex would jump to a neighbour (0.3-1 mm) when noise far
    // below the scan's resolution swaps two norms, and every later stage measures from the tip.
    constexpr double kWindowMm = 5.0;  // a fingertip's radius: the peak's neighbourhood
    constexpr double kTauMm = 0.3;     // norms this far below the peak weigh 1/e
    const auto near = VerticesNear(framed, result.tip_points, 1.5 * kWindowMm);
    for (int f = 0; f < 5; ++f) {
      // A fused thumb's tip lies where its section leaves the index's, below the index's side:
      // the Hand norm's peak about it is on the index.
      if (f == 0 && fused_end >= 0) continue;
      if (f <= 1 && pinch_end >= 0) continue;  // a pinch's tips are where its fingers' lines meet
      std::vector<double> values(near[f].size());
      for (size_t k = 0; k < values.size(); ++k) values[k] = norms[near[f][k]];
      const SoftPeak peak = SoftPeakOf(framed, near[f], values, result.tip_points[f], kWindowMm, kTauMm);
      const dvec3 d = peak.mean - origin;
      if (peak.weight > 0 && glm::length(d) > 0) result.tip_points[f] = origin + peak.peak * glm::normalize(d);
    }
  }
}

}  // namespace handrig::stages
