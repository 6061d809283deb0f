#pragma once
/// Pictures of a recorded run (Cairo): the field with the concentration map (grey
/// levels, white = visited often, as in the paper), the Voronoi cells, obstacles, targets
/// and their trapping rings, trajectories and the robots coloured by mode, with a legend,
/// a scale bar and the step written on it. PNG or SVG.
#include <cairo.h>

#include <string>
#include <vector>

#include "idl/proto/recording.hpp"

namespace swarm::render {

struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
  bool operator==(const Rgb&) const = default;
};

/// A colour of 8-bit channels (exact in a PNG).
constexpr Rgb rgb255(int r, int g, int b) { return Rgb{r / 255.0, g / 255.0, b / 255.0}; }

/// Fill colour of a robot in `mode` (searching green, leading blue, trapping orange,
/// finished violet, failed red).
Rgb mode_colour(AgentMode mode);
/// Grey level of a cell visited `visits` times: black never, white four times or more.
Rgb visits_colour(std::uint32_t visits);
/// Colour of cells inside static obstacles and of obstacles.
Rgb obstacle_colour();
/// Background around the field and of the legend.
Rgb paper_colour();

/// Where the field lies in the picture: `px_per_m` pixels per metre, a margin around
/// it and the legend on the right. Pixels: x right, y down, (0, 0) the top-left corner.
struct FieldView {
  double field_width = 0.0;  ///< m
  double field_height = 0.0;  ///< m
  double px_per_m = 1.0;
  int margin_px = 24;
  int legend_px = 230;
  /// Whole picture (px).
  int width() const;
  int height() const;
  /// Pixel coordinates of mission point `p` (m).
  Vec2 to_pixel(const Vec2& p) const;
};

/// A view whose field's longer side is `field_px` pixels.
/// @throws std::invalid_argument if field_px is not positive.
FieldView view_for(const RecordingHeader& header, int field_px);

/// Robot trajectories: the positions of every recorded step so far.
struct Trails {
  /// By robot: (step, position) of the recorded steps it was alive at.
  std::vector<std::vector<std::pair<Step, Vec2>>> per_robot;
  void add(const RecordedStep& step);
};

/// What a picture shows (all by default).
struct Layers {
  bool concentration = true;
  bool voronoi = true;
  bool trails = true;
  /// Only the trajectory of the last this many steps (0: all of it).
  Step trail_steps = 300;
  bool legend = true;
};

/// Draws the replayed state at its current step into `cr` (the surface of view.width() x
/// view.height() pixels). @throws std::logic_error if nothing was applied to `state`.
void draw_field(cairo_t* cr, const FieldView& view, const RecordingHeader& header, const ReplayState& state,
                const Trails& trails, const Layers& layers = {});

enum class Format { kPng, kSvg };

/// Format of a file name's extension (.png / .svg). @throws std::invalid_argument otherwise.
Format format_of(const std::string& path);

/// One picture of the state at its current step.
/// @throws std::runtime_error if the file cannot be written.
void write_picture(const std::string& path, const FieldView& view, const RecordingHeader& header,
                   const ReplayState& state, const Trails& trails, const Layers& layers = {});

/// A moment of the run for a contact sheet.
struct Moment {
  ReplayState state;
  Trails trails;
};

/// Up to 4 moments side by side in a 2 x 2 sheet (like the paper's Fig. 5), each with its
/// step; the legend once, on the right. @throws std::runtime_error if writing fails.
void write_contact_sheet(const std::string& path, const FieldView& panel_view, const RecordingHeader& header,
                         const std::vector<Moment>& moments);

/// @throws std::runtime_error naming `what` if `status` is a cairo error.
void check_cairo(cairo_status_t status, const std::string& what);

}  // namespace swarm::render
