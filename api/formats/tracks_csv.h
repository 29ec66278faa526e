// GET /missions/{id}/tracks.csv: every estimate of every stored tick, one row each, as CSV
// (RFC 4180: a header line, CRLF line ends, a field quoted only when it holds a comma, a quote
// or a line break).
//
//   t,time_s,label,kind,r,x,y,var_x,cov_xy,var_y
//
// t is the tick, time_s the mission time t * dt in seconds, x and y the estimate's mean (m),
// var_x, cov_xy and var_y its position covariance (m^2). Numbers are printed in the shortest
// form that reads back as the same double, so the CSV loses nothing of the tick message; a
// null in the message (how nlohmann writes a NaN) is an empty field.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace unisat::api {

/// The header line, CRLF included.
std::string tracks_csv_header();

/// Appends one row per estimate of `tick` to `out`; a tick without estimates adds nothing.
/// `tick` is a stored tick message (api/wire/tick_json.h: "t" and "estimates": [{"label", "kind",
/// "r", "mean": [x, y], "cov": [[xx, xy], [yx, yy]]}]), trusted to have that shape: a well-formed
/// tick throws nothing, a tick missing those fields throws nlohmann::json::exception.
void append_tracks_csv(std::string& out, const nlohmann::json& tick, double dt);

}  // namespace unisat::api
