#pragma once
/// Small Cairo helpers shared by the pictures and the plots (pixels, y down).
#include <cairo-svg.h>
#include <cairo.h>

#include <string>

#include "tools/render/core/picture.hpp"

namespace swarm::render {

inline void set_colour(cairo_t* cr, const Rgb& c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

/// Adds the segment a -> b to the current path (stroke it after).
inline void line(cairo_t* cr, const Vec2& a, const Vec2& b) {
  cairo_move_to(cr, a.x(), a.y());
  cairo_line_to(cr, b.x(), b.y());
}

/// Width (px) of `text` at `size` in the sans-serif face.
inline double text_width(cairo_t* cr, const std::string& text, double size) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  return ext.x_advance;
}

/// `text` with its baseline starting at `at`.
inline void text_at(cairo_t* cr, const Vec2& at, const std::string& text, double size, const Rgb& colour) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  set_colour(cr, colour);
  cairo_move_to(cr, at.x(), at.y());
  cairo_show_text(cr, text.c_str());
}

/// `text` in a white box whose top-left corner is `at`.
inline void label_box(cairo_t* cr, const Vec2& at, const std::string& text, double size) {
  const double w = text_width(cr, text, size);
  cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
  cairo_rectangle(cr, at.x(), at.y(), w + 10.0, size + 8.0);
  cairo_fill(cr);
  text_at(cr, Vec2(at.x() + 5.0, at.y() + size + 2.0), text, size, Rgb{0.0, 0.0, 0.0});
}

/// A surface for `path` (PNG: an image surface, written at the end; SVG: a file surface).
struct Canvas {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  Format format = Format::kPng;
  std::string path;

  /// @throws std::invalid_argument for a name that is not .png or .svg, std::runtime_error
  /// if cairo fails.
  Canvas(const std::string& file, int width, int height) : format(format_of(file)), path(file) {
    surface = format == Format::kPng ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)
                                     : cairo_svg_surface_create(file.c_str(), width, height);
    check_cairo(cairo_surface_status(surface), file);
    cr = cairo_create(surface);
    set_colour(cr, paper_colour());
    cairo_paint(cr);
  }
  /// Writes the file. @throws std::runtime_error naming it if cairo fails.
  void finish() {
    check_cairo(cairo_status(cr), path);
    if (format == Format::kPng) {
      check_cairo(cairo_surface_write_to_png(surface, path.c_str()), path);
    } else {
      cairo_surface_finish(surface);
      check_cairo(cairo_surface_status(surface), path);
    }
  }
  ~Canvas() {
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
};

}  // namespace swarm::render
