// SPDX-License-Identifier: MIT
// io/script.hpp: the tagged script (the animator's text) and its alignment to the audio.
//
// Format: one line per utterance, `speaker_name: text`, the name being an agent of the
// scene. Empty lines and lines starting with '#' are ignored. Tags are embedded in the
// text and enclose words:
//
//   alice: I was <avert-up>thinking about it<avert-up/> and then <nod amp=10 dur=0.6>yes</nod>
//   bob: <look-at:lamp>Look at that</look-at> <no-aversion>right now</no-aversion>
//
//   gaze:     <avert-up> <avert-down> <avert-left> <avert-right>  <no-aversion> <aversion>
//             <look-at:NAME> (NAME = a hotspot or another agent of the scene)
//   gestures: <nod> <shake> <tilt> <eye-roll> <look-up>, optional numeric attributes
//             `key=value` on the opening tag (passed to the motion layer uninterpreted)
//   closing:  <tag/> (the paper's form) or </tag>; </look-at> closes the innermost look-at,
//             <look-at:NAME/> and </look-at:NAME> the one naming NAME.
//   instant:  a gesture <tag/> with no open <tag> of its speaker (XML style: <nod/>) is an
//             instantaneous gesture at the next word (a point tag, as a tag enclosing no word).
// A tag may stay open over several lines of its speaker; it belongs to the speaker of the
// line that opens it and spans the words of that speaker it encloses. Errors (with "line L,
// column C"): unknown speaker, unknown tag, unknown NAME, unclosed tag, closing a tag that is
// not open (other than a gesture's <tag/>), malformed attributes, a line without "name:".
//
// Alignment (align_script): per agent, the script's words are aligned to the timed words of
// that agent's transcript (io/whisper.hpp) by global sequence alignment (Needleman–Wunsch)
// of normalised tokens (ASCII lower case, letters and digits only): match +2, a near miss
// (edit distance <= 1/3 of the longer word) +1, other substitution −1, gap −1. Aligned words
// take the transcript word's times; unaligned script words share the gap between their
// aligned neighbours evenly. So recognition errors (insertions, deletions, misspellings)
// shift nothing but the words concerned. Without a timed transcript, the agent's script
// lines are laid on its voice-activity segments: with more segments than lines the shortest
// pauses are bridged until the counts agree, then line i goes on segment i; with fewer
// segments than lines, by cumulative character share over the concatenated speech time;
// within a line words are spread by length. A tag takes [start of its first word, end of its last word);
// a tag enclosing no word is a point at the start of the next word (or the end of the
// previous one).
#pragma once

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "../gaze/aversion_features.hpp"  // gaze::interval
#include "../gaze/tags.hpp"
#include "error.hpp"
#include "file.hpp"
#include "whisper.hpp"

namespace s3gaze::io {

struct script_word {
  std::string text;  ///< as written
  std::string norm;  ///< normalised token (may be empty for pure punctuation)
  int line = 0, column = 0;
};

struct script_line {
  int agent = -1;
  std::size_t first_word = 0, end_word = 0;  ///< into parsed_script::words[agent]
  int line = 0;
};

struct script_tag {
  gaze::tag_kind kind = gaze::tag_kind::no_aversion;
  int agent = -1;
  int target_hotspot = -1, target_agent = -1;
  std::size_t first_word = 0, end_word = 0;  ///< enclosed words [first, end) of the agent
  static_vector<gaze::tag_attribute, gaze::k_max_tag_attributes> attributes;
  int line = 0, column = 0;
};

struct parsed_script {
  std::vector<std::vector<script_word>> words;  ///< per agent, in script order
  std::vector<script_line> lines;
  std::vector<script_tag> tags;
  std::vector<std::string> agent_names;  ///< the scene's agent names, for messages
  std::string path;
};

/// Normalised token: ASCII letters lower-cased and digits; everything else dropped.
inline std::string normalize_token(const std::string& w) {
  std::string n;
  for (char c : w) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) n += static_cast<char>(std::tolower(u));
    else if (u >= 0x80) n += c;  // keep UTF-8 bytes (non-English words still match)
  }
  return n;
}

namespace detail {

inline bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
}

}  // namespace detail

namespace detail {

/// parse_script's steps, one line at a time: split "speaker: text" (speaker), read its words
/// and tags (words_and_tags), each tag's name and target (tag_head), then either close the
/// innermost matching open tag (close_tag) or open a new one with its attributes
/// (open_tag, attributes); at the end every tag must be closed (finish). The first problem
/// stops the parse and is kept in `problem` ("line L, column C" + what is wrong).
template <class Scene>
struct script_parser {
  const Scene& sc;
  std::string file;
  parsed_script out;
  std::vector<std::size_t> open;  ///< indices into out.tags of the tags still open
  std::optional<error> problem;
  int line_no = 0;

  bool fail(int line, int col, const std::string& what) {
    if (!problem)
      problem = make_error(file, "line " + std::to_string(line) + ", column " + std::to_string(col), what);
    return false;
  }
  std::string agent_name(int a) const { return sc.agents[static_cast<std::size_t>(a)].name.c_str(); }

  /// One line of the script (without its newline).
  bool line(const std::string& text) {
    std::size_t i = 0;
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i == text.size() || text[i] == '#') return true;  // blank or comment
    int agent = -1;
    std::size_t body = 0;
    if (!speaker(text, i, agent, body)) return false;
    script_line sl;
    sl.agent = agent;
    sl.line = line_no;
    sl.first_word = out.words[static_cast<std::size_t>(agent)].size();
    if (!words_and_tags(text, body, agent)) return false;
    sl.end_word = out.words[static_cast<std::size_t>(agent)].size();
    out.lines.push_back(sl);
    return true;
  }

  /// "name:" at the start of a line -> the agent; `body` is the first byte after the colon.
  bool speaker(const std::string& text, std::size_t i, int& agent, std::size_t& body) {
    const std::size_t colon = text.find(':', i);
    const std::size_t lt = text.find('<', i);
    if (colon == std::string::npos || (lt != std::string::npos && lt < colon))
      return fail(line_no, static_cast<int>(i) + 1, "expected 'speaker: text'");
    std::size_t ne = colon;
    while (ne > i && std::isspace(static_cast<unsigned char>(text[ne - 1]))) --ne;
    const std::string name = text.substr(i, ne - i);
    agent = sc.find_agent(name.c_str(), name.size());
    if (agent < 0) return fail(line_no, static_cast<int>(i) + 1, "unknown speaker '" + name + "'");
    body = colon + 1;
    return true;
  }

  /// The words (split at white space and tags) and the tags of one line's text.
  bool words_and_tags(const std::string& text, std::size_t k, int agent) {
    auto& words = out.words[static_cast<std::size_t>(agent)];
    std::string cur;
    int cur_col = 0;
    auto flush_word = [&]() {
      if (cur.empty()) return;
      script_word w;
      w.text = cur;
      w.norm = normalize_token(cur);
      w.line = line_no;
      w.column = cur_col;
      if (!w.norm.empty()) words.push_back(std::move(w));
      cur.clear();
    };
    while (k < text.size()) {
      const char c = text[k];
      if (c == '<') {
        flush_word();
        const std::size_t close = text.find('>', k);
        const int col = static_cast<int>(k) + 1;
        if (close == std::string::npos) return fail(line_no, col, "'<' without '>'");
        if (!tag(text, text.substr(k + 1, close - k - 1), col, agent)) return false;
        k = close + 1;
        continue;
      }
      if (std::isspace(static_cast<unsigned char>(c))) {
        flush_word();
      } else {
        if (cur.empty()) cur_col = static_cast<int>(k) + 1;
        cur += c;
      }
      ++k;
    }
    flush_word();
    return true;
  }

  /// What a tag's head says: kind, target, where the attributes start, and its form.
  struct head {
    gaze::tag_kind kind = gaze::tag_kind::no_aversion;
    std::string name, target;
    int target_hotspot = -1, target_agent = -1;
    std::size_t rest = 0;         ///< first byte of the attributes in the body
    bool leading_slash = false;   ///< </tag>
    bool trailing_slash = false;  ///< <tag/>
  };

  /// The body between '<' and '>' at column `col` of `text`.
  bool tag(const std::string& text, std::string body, int col, int agent) {
    head h;
    if (!tag_head(text, body, col, agent, h)) return false;
    if (h.leading_slash) return close_tag(h, body, col, agent);
    if (h.trailing_slash) {
      // <tag/> closes an open <tag> of this speaker; with none open it is an instantaneous
      // gesture at the next word (<nod/>); any other kind needs an open tag.
      if (find_open(h, agent) < open.size()) return close_tag(h, body, col, agent);
      if (!gaze::is_gesture(h.kind) || !h.target.empty())
        return close_tag(h, body, col, agent);  // reports "has no open <tag>"
      if (!open_tag(h, body, col, agent)) return false;
      out.tags.back().end_word = out.tags.back().first_word;  // encloses no word: a point
      open.pop_back();
      return true;
    }
    return open_tag(h, body, col, agent);
  }

  bool tag_head(const std::string& text, std::string& body, int col, int agent, head& h) {
    if (!body.empty() && body[0] == '/') {
      h.leading_slash = true;
      body.erase(0, 1);
    } else if (!body.empty() && body.back() == '/') {
      h.trailing_slash = true;
      body.pop_back();
    }
    std::size_t b = 0;
    while (b < body.size() && std::isspace(static_cast<unsigned char>(body[b]))) ++b;
    std::size_t e = b;
    while (e < body.size() && (is_name_char(body[e]) || body[e] == ':')) ++e;
    h.name = body.substr(b, e - b);
    h.rest = e;
    const std::size_t tc = h.name.find(':');
    if (tc != std::string::npos) {
      h.target = h.name.substr(tc + 1);
      h.name = h.name.substr(0, tc);
    }
    if (!gaze::tag_from_name(h.name.data(), h.name.size(), h.kind))
      return fail(line_no, col, "unknown tag '" + h.name + "'");
    const bool closing = h.leading_slash || h.trailing_slash;
    if (h.kind == gaze::tag_kind::look_at && h.target.empty() && !closing)
      return fail(line_no, col, "look-at needs a target: <look-at:NAME>");
    if (h.kind != gaze::tag_kind::look_at && !h.target.empty())
      return fail(line_no, col, "tag '" + h.name + "' takes no ':NAME'");
    if (h.target.empty()) return true;
    h.target_hotspot = sc.find_hotspot(h.target.c_str(), h.target.size());
    if (h.target_hotspot < 0) h.target_agent = sc.find_agent(h.target.c_str(), h.target.size());
    if (h.target_hotspot < 0 && h.target_agent < 0) {
      const std::size_t tcol = text.find(':', static_cast<std::size_t>(col - 1));
      return fail(line_no, tcol != std::string::npos ? static_cast<int>(tcol) + 2 : col,
                  "unknown name '" + h.target + "' (not a hotspot or agent of the scene)");
    }
    if (h.target_agent == agent) return fail(line_no, col, "an agent cannot look at itself");
    return true;
  }

  /// The innermost open tag of this kind (and target) of this speaker; open.size() if none.
  std::size_t find_open(const head& h, int agent) const {
    for (std::size_t q = open.size(); q-- > 0;) {
      const script_tag& t = out.tags[open[q]];
      if (t.kind != h.kind || t.agent != agent) continue;
      if (!h.target.empty() && (t.target_hotspot != h.target_hotspot || t.target_agent != h.target_agent)) continue;
      return q;
    }
    return open.size();
  }

  bool close_tag(const head& h, const std::string& body, int col, int agent) {
    std::size_t rest = h.rest;
    while (rest < body.size() && std::isspace(static_cast<unsigned char>(body[rest]))) ++rest;
    if (rest != body.size()) return fail(line_no, col, "a closing tag takes no attributes");
    const std::size_t found = find_open(h, agent);
    if (found == open.size())
      return fail(line_no, col, "closing tag '" + h.name + "' has no open <" + h.name + "> of " + agent_name(agent));
    out.tags[open[found]].end_word = out.words[static_cast<std::size_t>(agent)].size();
    open.erase(open.begin() + static_cast<std::ptrdiff_t>(found));
    return true;
  }

  bool open_tag(const head& h, const std::string& body, int col, int agent) {
    script_tag t;
    t.kind = h.kind;
    t.agent = agent;
    t.target_hotspot = h.target_hotspot;
    t.target_agent = h.target_agent;
    t.first_word = out.words[static_cast<std::size_t>(agent)].size();
    t.line = line_no;
    t.column = col;
    if (!attributes(h, body, col, t)) return false;
    out.tags.push_back(t);
    open.push_back(out.tags.size() - 1);
    return true;
  }

  /// key=value pairs (finite numbers) after the tag's name; only gestures take them.
  bool attributes(const head& h, const std::string& body, int col, script_tag& t) {
    std::size_t q = h.rest;
    while (q < body.size()) {
      while (q < body.size() && std::isspace(static_cast<unsigned char>(body[q]))) ++q;
      if (q >= body.size()) break;
      const std::size_t eq = body.find('=', q);
      if (eq == std::string::npos) return fail(line_no, col, "attribute without '=': " + body.substr(q));
      std::string key = body.substr(q, eq - q);
      while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
      std::size_t v = eq + 1;
      while (v < body.size() && std::isspace(static_cast<unsigned char>(body[v]))) ++v;
      std::size_t ve = v;
      while (ve < body.size() && !std::isspace(static_cast<unsigned char>(body[ve]))) ++ve;
      std::string val = body.substr(v, ve - v);
      if (!val.empty() && val.front() == '"' && val.back() == '"' && val.size() >= 2) val = val.substr(1, val.size() - 2);
      char* endp = nullptr;
      const double d = std::strtod(val.c_str(), &endp);
      if (val.empty() || endp != val.c_str() + val.size() || !std::isfinite(d))
        return fail(line_no, col, "attribute '" + key + "' needs a finite number, got '" + val + "'");
      if (!gaze::is_gesture(h.kind)) return fail(line_no, col, "tag '" + h.name + "' takes no attributes");
      gaze::tag_attribute at;
      if (key.empty() || !at.key.assign(key.data(), key.size())) return fail(line_no, col, "bad attribute name '" + key + "'");
      at.value = static_cast<float>(d);
      if (!t.attributes.push_back(at))
        return fail(line_no, col, "at most " + std::to_string(gaze::k_max_tag_attributes) + " attributes");
      q = ve;
    }
    return true;
  }

  /// After the last line: no tag may stay open.
  bool finish() {
    if (open.empty()) return true;
    const script_tag& t = out.tags[open.front()];
    return fail(t.line, t.column, std::string("unclosed tag <") + gaze::tag_name(t.kind) + "> of " + agent_name(t.agent));
  }
};

}  // namespace detail

/// Parses a tagged script against a scene (agent and hotspot names).
template <class Scene>
result<parsed_script> parse_script(const std::string& text, const Scene& sc, const std::string& file) {
  detail::script_parser<Scene> p{sc, file, {}, {}, {}, 0};
  p.out.path = file;
  p.out.words.resize(sc.agents.size());
  for (std::size_t a = 0; a < sc.agents.size(); ++a) p.out.agent_names.push_back(sc.agents[a].name.c_str());
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++p.line_no;
    if (!p.line(line)) return *p.problem;
    if (eol == text.size()) break;
    pos = eol + 1;
  }
  if (!p.finish()) return *p.problem;
  return std::move(p.out);
}

template <class Scene>
result<parsed_script> load_script(const std::string& path, const Scene& sc) {
  auto text = read_file(path);
  if (!text) return text.err();
  return parse_script(*text, sc, path);
}

// ---- alignment ------------------------------------------------------------------------

namespace detail {
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
inline int pair_score(const std::string& a, const std::string& b) {
  if (a == b) return 2;
  const std::size_t L = std::max(a.size(), b.size());
  if (L == 0) return -1;
  const std::size_t dl = a.size() > b.size() ? a.size() - b.size() : b.size() - a.size();
  if (3 * dl > L) return -1;  // the length difference alone exceeds the near-miss bound
  const std::size_t d = edit_distance(a, b);
  return 3 * d <= L ? 1 : -1;
}
}  // namespace detail

/// Global alignment of two token sequences. Returns, for each token of `a`, the index of
/// the token of `b` it is aligned to, or -1 (gap / poor substitution).
inline std::vector<long> align_tokens(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<long> map(n, -1);
  if (n == 0 || m == 0) return map;
  constexpr int gap = -1;
  // Pair scores are cached per pair of distinct tokens (a dialogue has few distinct words).
  std::unordered_map<std::string, std::size_t> ids_a, ids_b;
  std::vector<std::size_t> ia(n), ib(m);
  std::vector<const std::string*> ua, ub;
  for (std::size_t i = 0; i < n; ++i) {
    auto it = ids_a.emplace(a[i], ua.size());
    if (it.second) ua.push_back(&a[i]);
    ia[i] = it.first->second;
  }
  for (std::size_t j = 0; j < m; ++j) {
    auto it = ids_b.emplace(b[j], ub.size());
    if (it.second) ub.push_back(&b[j]);
    ib[j] = it.first->second;
  }
  const bool cache = ua.size() * ub.size() <= (std::size_t{1} << 24);
  std::vector<signed char> memo(cache ? ua.size() * ub.size() : 0, static_cast<signed char>(127));
  auto score = [&](std::size_t i, std::size_t j) -> int {
    if (!cache) return detail::pair_score(a[i], b[j]);
    signed char& c = memo[ia[i] * ub.size() + ib[j]];
    if (c == 127) c = static_cast<signed char>(detail::pair_score(*ua[ia[i]], *ub[ib[j]]));
    return c;
  };
  // Full DP with a byte traceback: n*m bytes (a one-hour dialogue, ~5000 x 5000 words: 25 MB).
  std::vector<int> prev(m + 1), cur(m + 1);
  std::vector<unsigned char> tb((n + 1) * (m + 1));  // 0 diag, 1 up (gap in b), 2 left
  for (std::size_t j = 0; j <= m; ++j) {
    prev[j] = static_cast<int>(j) * gap;
    tb[j] = 2;
  }
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = static_cast<int>(i) * gap;
    tb[i * (m + 1)] = 1;
    for (std::size_t j = 1; j <= m; ++j) {
      const int d = prev[j - 1] + score(i - 1, j - 1);
      const int u = prev[j] + gap;
      const int l = cur[j - 1] + gap;
      unsigned char dir = 0;
      int best = d;
      if (u > best) best = u, dir = 1;
      if (l > best) best = l, dir = 2;
      cur[j] = best;
      tb[i * (m + 1) + j] = dir;
    }
    std::swap(prev, cur);
  }
  std::size_t i = n, j = m;
  while (i > 0 && j > 0) {
    const unsigned char dir = tb[i * (m + 1) + j];
    if (dir == 0) {
      if (score(i - 1, j - 1) > 0) map[i - 1] = static_cast<long>(j - 1);
      --i;
      --j;
    } else if (dir == 1) {
      --i;
    } else {
      --j;
    }
  }
  return map;
}

/// What align_script knows of one agent's speech: its timed transcript words (preferred)
/// or its voice-activity segments.
struct agent_speech {
  std::vector<timed_word> words;
  std::vector<gaze::interval> vad;
};

/// How one agent's script words met its transcript (align_script's report).
struct script_alignment_stats {
  std::size_t words = 0;    ///< script words of the agent
  std::size_t matched = 0;  ///< of them, aligned to a transcript word (exact or near miss)
  bool timed = false;       ///< aligned to a timed transcript (else laid on voice activity)
};

/// Times of every script word of every agent: [agent][word] -> interval. `stats`, when
/// given, receives one entry per agent.
inline result<std::vector<std::vector<gaze::interval>>> time_script_words(
    const parsed_script& ps, const std::vector<agent_speech>& speech,
    std::vector<script_alignment_stats>* stats = nullptr) {
  std::vector<std::vector<gaze::interval>> times(ps.words.size());
  if (stats) stats->assign(ps.words.size(), script_alignment_stats{});
  for (std::size_t a = 0; a < ps.words.size(); ++a) {
    const auto& sw = ps.words[a];
    auto& tw = times[a];
    tw.assign(sw.size(), gaze::interval{});
    if (sw.empty()) continue;
    const agent_speech* sp = a < speech.size() ? &speech[a] : nullptr;
    if (sp && !sp->words.empty()) {
      std::vector<std::string> ta, tb;
      for (const auto& w : sw) ta.push_back(w.norm);
      for (const auto& w : sp->words) tb.push_back(normalize_token(w.text));
      const std::vector<long> map = align_tokens(ta, tb);
      if (stats) {
        (*stats)[a].words = sw.size();
        (*stats)[a].timed = true;
        for (long m : map) (*stats)[a].matched += m >= 0 ? 1u : 0u;
      }
      // fill aligned, then spread the unaligned runs between neighbours
      for (std::size_t i = 0; i < sw.size(); ++i)
        if (map[i] >= 0) tw[i] = {sp->words[static_cast<std::size_t>(map[i])].start_s,
                                  sp->words[static_cast<std::size_t>(map[i])].end_s};
      for (std::size_t i = 0; i < sw.size();) {
        if (map[i] >= 0) {
          ++i;
          continue;
        }
        std::size_t e = i;
        while (e < sw.size() && map[e] < 0) ++e;
        double lo = i > 0 ? tw[i - 1].end_s : sp->words.front().start_s;
        double hi = e < sw.size() ? tw[e].start_s : sp->words.back().end_s;
        if (i == 0 && lo > hi) lo = hi;
        if (hi < lo) hi = lo;
        const double step = (hi - lo) / static_cast<double>(e - i);
        for (std::size_t q = i; q < e; ++q)
          tw[q] = {lo + step * static_cast<double>(q - i), lo + step * static_cast<double>(q - i + 1)};
        i = e;
      }
      continue;
    }
    if (!sp || sp->vad.empty()) {
      const std::string name = a < ps.agent_names.size() ? ps.agent_names[a] : "#" + std::to_string(a);
      return make_error(ps.path, "line " + std::to_string(sw.front().line) + ", column " + std::to_string(sw.front().column),
                        "agent '" + name + "' has no timed transcript and no voice activity (its audio is silent)" +
                            ": cannot place its script lines in time");
    }
    // lines of this agent
    std::vector<const script_line*> lines;
    for (const auto& l : ps.lines)
      if (l.agent == static_cast<int>(a) && l.end_word > l.first_word) lines.push_back(&l);
    auto spread = [&](std::size_t first, std::size_t end, double t0, double t1) {
      std::size_t total = 0;
      for (std::size_t q = first; q < end; ++q) total += sw[q].text.size() + 1;
      double t = t0;
      for (std::size_t q = first; q < end; ++q) {
        const double d = total ? (t1 - t0) * static_cast<double>(sw[q].text.size() + 1) / static_cast<double>(total) : 0.0;
        tw[q] = {t, t + d};
        t += d;
      }
    };
    // More segments than lines (pauses inside lines): bridge the shortest pauses until the
    // counts agree; the pauses between lines (turns of the other speakers) are the long ones.
    std::vector<gaze::interval> segs = sp->vad;
    while (segs.size() > lines.size() && segs.size() > 1) {
      std::size_t best = 0;
      for (std::size_t i = 1; i + 1 < segs.size(); ++i)
        if (segs[i + 1].start_s - segs[i].end_s < segs[best + 1].start_s - segs[best].end_s) best = i;
      segs[best].end_s = segs[best + 1].end_s;
      segs.erase(segs.begin() + static_cast<std::ptrdiff_t>(best) + 1);
    }
    if (lines.size() == segs.size()) {
      for (std::size_t l = 0; l < lines.size(); ++l)
        spread(lines[l]->first_word, lines[l]->end_word, segs[l].start_s, segs[l].end_s);
    } else {
      // cumulative character share over the concatenated speech time
      double total_speech = 0.0;
      for (const auto& s : sp->vad) total_speech += std::max(0.0, s.end_s - s.start_s);
      std::size_t total_chars = 0;
      for (const auto& w : sw) total_chars += w.text.size() + 1;
      auto at = [&](double frac) {
        double want = frac * total_speech;
        for (const auto& s : sp->vad) {
          const double d = std::max(0.0, s.end_s - s.start_s);
          if (want <= d) return s.start_s + want;
          want -= d;
        }
        return sp->vad.back().end_s;
      };
      std::size_t acc = 0;
      for (std::size_t q = 0; q < sw.size(); ++q) {
        const double f0 = static_cast<double>(acc) / static_cast<double>(total_chars);
        acc += sw[q].text.size() + 1;
        const double f1 = static_cast<double>(acc) / static_cast<double>(total_chars);
        tw[q] = {at(f0), at(f1)};
      }
    }
  }
  return times;
}

/// Aligns the script and returns its tags with times (gaze::tag_span, ready for the
/// planner and the motion layer). speech[a] describes agent a (missing entries = none).
inline result<std::vector<gaze::tag_span>> align_script(const parsed_script& ps,
                                                        const std::vector<agent_speech>& speech,
                                                        std::vector<script_alignment_stats>* stats = nullptr) {
  auto times = time_script_words(ps, speech, stats);
  if (!times) return times.err();
  std::vector<gaze::tag_span> out;
  for (const script_tag& t : ps.tags) {
    const auto& tw = (*times)[static_cast<std::size_t>(t.agent)];
    gaze::tag_span s;
    s.kind = t.kind;
    s.agent = t.agent;
    s.target_hotspot = t.target_hotspot;
    s.target_agent = t.target_agent;
    s.attributes = t.attributes;
    s.line = t.line;
    s.column = t.column;
    if (t.end_word > t.first_word) {
      s.start_s = tw[t.first_word].start_s;
      s.end_s = tw[t.end_word - 1].end_s;
    } else if (t.first_word < tw.size()) {
      s.start_s = s.end_s = tw[t.first_word].start_s;
    } else if (!tw.empty()) {
      s.start_s = s.end_s = tw.back().end_s;
    }
    out.push_back(s);
  }
  return out;
}

/// Speech description of an agent from a loaded transcript.
inline agent_speech speech_from_transcript(const transcript& tr) {
  agent_speech s;
  s.words = tr.words();
  for (const auto& seg : tr.segments) s.vad.push_back({seg.start_s, seg.end_s});
  return s;
}

}  // namespace s3gaze::io
