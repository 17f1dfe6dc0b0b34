// SPDX-License-Identifier: MIT
// io/export_svg.hpp: a timeline per agent, readable at a glance (docs/output-formats.md, "SVG").
//
// One panel per agent, stacked, sharing a time axis in seconds. Lanes, top to bottom:
// speech (bars where the agent speaks), gaze state (bars where averted; a thin line where
// focused on the partner), p_avert (0..1 curve, dashed at 0.5), head yaw and pitch (degrees),
// eye yaw (left and right, degrees), blinks (bars while the lids are more than half closed).
// Curves are drawn at one point per pixel column at most (the frame nearest the column);
// bars are exact runs of frames.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "animation.hpp"

namespace s3gaze::io {

inline result<std::string> encode_svg(const animation& a, const export_options& opt) {
  using namespace detail::exp;
  if (auto v = validate(a); !v) return v.err();
  const double plot_w = std::max(200, opt.svg_width);
  const double left = 120, right = 20, top = 36;
  const double lane_speech = 16, lane_state = 16, lane_p = 54, lane_head = 90, lane_eye = 70, lane_blink = 14;
  const double gap = 8, title_h = 22, axis_h = 30;
  const double panel_h = title_h + lane_speech + lane_state + lane_p + lane_head + lane_eye + lane_blink + 6 * gap;
  const double width = left + plot_w + right;
  const double height = top + panel_h * static_cast<double>(a.agents.size()) + axis_h;
  const double dur = std::max(a.duration_s(), 1e-9);
  const std::size_t n = a.frame_count;
  auto X = [&](double t_s) { return left + plot_w * t_s / dur; };
  auto num = [](double v) { return fixed(v, 2); };
  std::string o;
  o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width) + "\" height=\"" + num(height) +
       "\" viewBox=\"0 0 " + num(width) + " " + num(height) + "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o += "<rect x=\"0\" y=\"0\" width=\"" + num(width) + "\" height=\"" + num(height) + "\" fill=\"#ffffff\"/>\n";
  o += "<text x=\"" + num(left) + "\" y=\"20\" font-size=\"14\" font-weight=\"bold\">s3gaze timeline: " +
       std::to_string(a.agents.size()) + " agent(s), " + fixed(a.duration_s(), 2) + " s at " + fixed(a.fps, 3) +
       " fps</text>\n";
  // time grid step: 1, 2, 5, 10, ... seconds, about 10-20 ticks
  double step = 1;
  for (double s : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 60.0, 120.0, 300.0, 600.0}) {
    step = s;
    if (dur / s <= 20) break;
  }
  const double grid_bottom = top + panel_h * static_cast<double>(a.agents.size());
  for (double t = 0; t <= dur + 1e-9; t += step) {
    o += "<line x1=\"" + num(X(t)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(X(t)) + "\" y2=\"" + num(grid_bottom) +
         "\" stroke=\"#e4e4e4\" stroke-width=\"1\"/>\n";
    o += "<text x=\"" + num(X(t)) + "\" y=\"" + num(grid_bottom + 14) + "\" text-anchor=\"middle\" fill=\"#444\">" +
         fixed(t, step < 1 ? 1 : 0) + "</text>\n";
  }
  o += "<text x=\"" + num(left + plot_w / 2) + "\" y=\"" + num(grid_bottom + 27) +
       "\" text-anchor=\"middle\" fill=\"#444\">time (s)</text>\n";

  // frame index for a pixel column
  const std::size_t cols = static_cast<std::size_t>(plot_w);
  auto curve = [&](const agent_track& t, auto&& value, double y0, double h, double lo, double hi,
                   const char* color, const char* extra) {
    if (n == 0) return;
    o += "<polyline fill=\"none\" stroke=\"";
    o += color;
    o += "\" stroke-width=\"1.3\" ";
    o += extra;
    o += " points=\"";
    const std::size_t pts = std::min(n, cols + 1);
    for (std::size_t i = 0; i < pts; ++i) {
      const std::size_t k = pts == 1 ? 0 : static_cast<std::size_t>(std::llround(static_cast<double>(i) * (n - 1) / (pts - 1)));
      double v = value(t.frames[k]);
      v = std::min(hi, std::max(lo, v));
      const double y = y0 + h - h * (v - lo) / (hi - lo);
      if (i) o += ' ';
      o += num(X(frame_time(a, k))) + "," + num(y);
    }
    o += "\"/>\n";
  };
  auto bars = [&](const agent_track& t, auto&& on, double y0, double h, const char* color) {
    std::size_t k = 0;
    while (k < n) {
      if (!on(t.frames[k])) {
        ++k;
        continue;
      }
      std::size_t e = k;
      while (e < n && on(t.frames[e])) ++e;
      const double x0 = X(frame_time(a, k)), x1 = X(frame_time(a, e));
      o += "<rect x=\"" + num(x0) + "\" y=\"" + num(y0) + "\" width=\"" + num(std::max(0.8, x1 - x0)) +
           "\" height=\"" + num(h) + "\" fill=\"" + color + "\"/>\n";
      k = e;
    }
  };
  auto label = [&](double y, const std::string& text, const char* color = "#222") {
    o += "<text x=\"" + num(left - 8) + "\" y=\"" + num(y) + "\" text-anchor=\"end\" fill=\"" + color + "\">" +
         xml_escape(text) + "</text>\n";
  };
  auto frame_box = [&](double y0, double h) {
    o += "<rect x=\"" + num(left) + "\" y=\"" + num(y0) + "\" width=\"" + num(plot_w) + "\" height=\"" + num(h) +
         "\" fill=\"none\" stroke=\"#bbb\" stroke-width=\"0.8\"/>\n";
  };
  auto hline = [&](double y, const char* style) {
    o += "<line x1=\"" + num(left) + "\" y1=\"" + num(y) + "\" x2=\"" + num(left + plot_w) + "\" y2=\"" + num(y) +
         "\" " + style + "/>\n";
  };
  auto range_of = [&](const agent_track& t, auto&& value) {
    double m = 0;
    for (const agent_frame& f : t.frames) m = std::max(m, std::fabs(static_cast<double>(value(f))));
    return std::max(10.0, std::ceil(m / 10.0) * 10.0);
  };

  for (std::size_t ai = 0; ai < a.agents.size(); ++ai) {
    const agent_track& t = a.agents[ai];
    double y = top + panel_h * static_cast<double>(ai);
    o += "<g id=\"agent-" + xml_escape(sanitize(t.name)) + "\">\n";
    o += "<text x=\"8\" y=\"" + num(y + 15) + "\" font-size=\"13\" font-weight=\"bold\">" + xml_escape(t.name) + "</text>\n";
    y += title_h;
    // speech
    frame_box(y, lane_speech);
    bars(t, [](const agent_frame& f) { return f.speech >= 0.5f; }, y + 2, lane_speech - 4, "#2e7d32");
    label(y + lane_speech - 4, "speech", "#2e7d32");
    y += lane_speech + gap;
    // state
    frame_box(y, lane_state);
    hline(y + lane_state / 2, "stroke=\"#1565c0\" stroke-width=\"1\"");
    bars(t, [](const agent_frame& f) { return f.state == 1; }, y + 2, lane_state - 4, "#ef6c00");
    label(y + lane_state - 4, "averted (state)", "#ef6c00");
    y += lane_state + gap;
    // p_avert
    frame_box(y, lane_p);
    hline(y + lane_p / 2, "stroke=\"#999\" stroke-dasharray=\"4 3\" stroke-width=\"0.8\"");
    curve(t, [](const agent_frame& f) { return static_cast<double>(f.p_avert); }, y, lane_p, 0.0, 1.0, "#6a1b9a", "");
    label(y + 12, "p_avert", "#6a1b9a");
    label(y + lane_p - 2, "0..1", "#888");
    y += lane_p + gap;
    // head yaw & pitch
    {
      auto yaw = [](const agent_frame& f) { return f.head[1] * k_deg; };
      auto pitch = [](const agent_frame& f) { return f.head[0] * k_deg; };
      const double r = std::max(range_of(t, yaw), range_of(t, pitch));
      frame_box(y, lane_head);
      hline(y + lane_head / 2, "stroke=\"#ccc\" stroke-width=\"0.8\"");
      curve(t, yaw, y, lane_head, -r, r, "#c62828", "");
      curve(t, pitch, y, lane_head, -r, r, "#00838f", "");
      label(y + 12, "head yaw (deg)", "#c62828");
      label(y + 26, "head pitch (deg)", "#00838f");
      label(y + lane_head - 2, "+-" + fixed(r, 0), "#888");
    }
    y += lane_head + gap;
    // eye yaw
    {
      auto ly = [](const agent_frame& f) { return f.eye_left[1] * k_deg; };
      auto ry = [](const agent_frame& f) { return f.eye_right[1] * k_deg; };
      const double r = std::max(range_of(t, ly), range_of(t, ry));
      frame_box(y, lane_eye);
      hline(y + lane_eye / 2, "stroke=\"#ccc\" stroke-width=\"0.8\"");
      curve(t, ly, y, lane_eye, -r, r, "#283593", "");
      curve(t, ry, y, lane_eye, -r, r, "#f9a825", "stroke-dasharray=\"3 2\"");
      label(y + 12, "eye yaw L (deg)", "#283593");
      label(y + 26, "eye yaw R (deg)", "#b28704");
      label(y + lane_eye - 2, "+-" + fixed(r, 0), "#888");
    }
    y += lane_eye + gap;
    // blinks
    frame_box(y, lane_blink);
    bars(t, [](const agent_frame& f) { return f.blink > 0.5f; }, y + 2, lane_blink - 4, "#37474f");
    label(y + lane_blink - 3, "blinks", "#37474f");
    o += "</g>\n";
  }
  o += "</svg>\n";
  return o;
}

}  // namespace s3gaze::io
