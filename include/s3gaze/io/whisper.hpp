// SPDX-License-Identifier: MIT
// io/whisper.hpp: reading Whisper transcripts (words, sentences and their times).
//
// Accepted forms:
//  * openai-whisper / faster-whisper / WhisperX JSON: {"segments": [{"start", "end",
//    "text", "words": [{"word", "start", "end", "probability"?}]?}], ...}. `words` needs
//    `--word_timestamps True`; without it only segment times are known.
//  * whisper.cpp `-oj` JSON: {"transcription": [{"offsets": {"from", "to"} (ms), "text"}]}.
// A segment is treated as a sentence (the turn-timing feature "time until the sentence
// ends" uses segment ends). Words without times (WhisperX leaves some) get times spread over
// their segment by character length.
#pragma once

#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "error.hpp"
#include "file.hpp"
#include "scene.hpp"  // detail::parse_json_text

namespace s3gaze::io {

struct timed_word {
  std::string text;  ///< as recognised (leading space and punctuation kept)
  double start_s = 0.0;
  double end_s = 0.0;
  bool timed = true;  ///< false when the times were spread (not given by the recogniser)
};

struct transcript_segment {
  double start_s = 0.0;
  double end_s = 0.0;
  std::string text;
  std::vector<timed_word> words;  ///< empty when the file has no word timestamps
};

struct transcript {
  std::vector<transcript_segment> segments;
  bool has_word_times = false;  ///< at least one word came with its own times
  std::string path;

  /// All words in order (segments without word lists contribute their text split on
  /// spaces, with times spread by length).
  std::vector<timed_word> words() const;
};

namespace detail {
/// Splits `text` on white space and spreads [start, end) over the pieces by length.
inline std::vector<timed_word> spread_words(const std::string& text, double start_s, double end_s) {
  std::vector<timed_word> w;
  std::size_t total = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    if (j > i) {
      w.push_back({text.substr(i, j - i), 0.0, 0.0, false});
      total += j - i + 1;
    }
    i = j;
  }
  double t = start_s;
  const double dur = end_s > start_s ? end_s - start_s : 0.0;
  for (auto& x : w) {
    const double d = total ? dur * static_cast<double>(x.text.size() + 1) / static_cast<double>(total) : 0.0;
    x.start_s = t;
    x.end_s = t + d;
    t += d;
  }
  return w;
}
}  // namespace detail

inline std::vector<timed_word> transcript::words() const {
  std::vector<timed_word> all;
  for (const auto& s : segments) {
    if (!s.words.empty()) {
      all.insert(all.end(), s.words.begin(), s.words.end());
    } else {
      auto w = detail::spread_words(s.text, s.start_s, s.end_s);
      all.insert(all.end(), w.begin(), w.end());
    }
  }
  return all;
}

/// Parses Whisper JSON text (`file` names it in errors).
inline result<transcript> parse_whisper(const std::string& text, const std::string& file) {
  auto parsed = detail::parse_json_text(text, file);
  if (!parsed) return parsed.err();
  const nlohmann::json& doc = *parsed;
  detail::json_reader r{file, {}};
  transcript out;
  out.path = file;
  if (!doc.is_object()) return make_error(file, "", "expected a JSON object");
  if (doc.contains("segments")) {
    const auto& segs = doc["segments"];
    if (!segs.is_array()) return make_error(file, "/segments", "expected an array");
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const std::string w = "/segments/" + std::to_string(i);
      const auto& js = segs[i];
      if (!js.is_object()) return make_error(file, w, "expected an object");
      transcript_segment s;
      if (!js.contains("start") || !js.contains("end"))
        return make_error(file, w, "segment needs 'start' and 'end'");
      if (!r.number(js["start"], w + "/start", s.start_s) || !r.number(js["end"], w + "/end", s.end_s))
        return *r.err;
      if (s.end_s < s.start_s) return make_error(file, w + "/end", "segment ends before it starts");
      if (js.contains("text") && !r.string(js["text"], w + "/text", s.text)) return *r.err;
      if (js.contains("words")) {
        const auto& jw = js["words"];
        if (!jw.is_array()) return make_error(file, w + "/words", "expected an array");
        for (std::size_t k = 0; k < jw.size(); ++k) {
          const std::string ww = w + "/words/" + std::to_string(k);
          if (!jw[k].is_object()) return make_error(file, ww, "expected an object");
          timed_word tw;
          const char* key = jw[k].contains("word") ? "word" : "text";
          if (!jw[k].contains(key)) return make_error(file, ww, "word needs 'word'");
          if (!r.string(jw[k][key], ww + "/" + key, tw.text)) return *r.err;
          if (jw[k].contains("start") && jw[k].contains("end")) {
            if (!r.number(jw[k]["start"], ww + "/start", tw.start_s) ||
                !r.number(jw[k]["end"], ww + "/end", tw.end_s))
              return *r.err;
            if (tw.end_s < tw.start_s) return make_error(file, ww + "/end", "word ends before it starts");
            out.has_word_times = true;
          } else {
            tw.timed = false;
          }
          s.words.push_back(std::move(tw));
        }
        // untimed words: spread between the neighbours' times (or the segment bounds)
        for (std::size_t k = 0; k < s.words.size(); ++k) {
          if (s.words[k].timed) continue;
          std::size_t e = k;
          while (e < s.words.size() && !s.words[e].timed) ++e;
          const double a = k > 0 ? s.words[k - 1].end_s : s.start_s;
          const double b = e < s.words.size() ? s.words[e].start_s : s.end_s;
          const double step = (b > a ? b - a : 0.0) / static_cast<double>(e - k);
          for (std::size_t q = k; q < e; ++q) {
            s.words[q].start_s = a + step * static_cast<double>(q - k);
            s.words[q].end_s = a + step * static_cast<double>(q - k + 1);
          }
          k = e;
        }
        if (s.text.empty())
          for (const auto& x : s.words) s.text += x.text;
      }
      out.segments.push_back(std::move(s));
    }
    return out;
  }
  if (doc.contains("transcription")) {  // whisper.cpp
    const auto& tr = doc["transcription"];
    if (!tr.is_array()) return make_error(file, "/transcription", "expected an array");
    for (std::size_t i = 0; i < tr.size(); ++i) {
      const std::string w = "/transcription/" + std::to_string(i);
      const auto& js = tr[i];
      if (!js.is_object() || !js.contains("offsets") || !js["offsets"].is_object())
        return make_error(file, w, "expected an object with 'offsets'");
      transcript_segment s;
      double from = 0, to = 0;
      if (!r.number(js["offsets"].value("from", nlohmann::json()), w + "/offsets/from", from) ||
          !r.number(js["offsets"].value("to", nlohmann::json()), w + "/offsets/to", to))
        return *r.err;
      s.start_s = from / 1000.0;
      s.end_s = to / 1000.0;
      if (s.end_s < s.start_s) return make_error(file, w + "/offsets/to", "segment ends before it starts");
      if (js.contains("text") && !r.string(js["text"], w + "/text", s.text)) return *r.err;
      out.segments.push_back(std::move(s));
    }
    return out;
  }
  return make_error(file, "", "not a Whisper transcript: no 'segments' or 'transcription'");
}

inline result<transcript> load_whisper(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.err();
  return parse_whisper(*text, path);
}

}  // namespace s3gaze::io
