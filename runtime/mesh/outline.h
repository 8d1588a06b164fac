// 2D embryo outlines: the polygon(s) a 2D embryo is filled in. The analytic shapes of the spec
// (disk, ellipse, rect) and mesh("file") outlines read from a text file.
//
// Outline file format (tolerant; documented in docs/language-notes.md):
//   - one vertex per line, "x y" (separated by spaces, tabs or a comma; extra columns such as
//     a z coordinate are ignored); '#' or '//' starts a comment; CRLF line ends are accepted;
//   - a blank line (or a line "end") closes the current loop; several loops are allowed and
//     nest by the even-odd rule (a loop inside another is a hole);
//   - OBJ is accepted too: "v x y [z]" lines give the vertices and "l i j k ..." lines
//     (1-based, negative = relative) give the loops; without "l" lines the vertices in file
//     order are one loop; other OBJ lines (vn, vt, o, g, s, f ...) are ignored;
//   - a loop is closed implicitly (a last vertex equal to the first is dropped), repeated
//     consecutive vertices are dropped, and either orientation is accepted.
// Errors name the file and line: a field that is not a number, a non-finite coordinate,
// a loop with fewer than 3 distinct vertices or no area, self-intersecting or crossing loops.
#pragma once

#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace sds::mesh {

struct Outline {
  // Closed loops (the last vertex connects to the first). After normalize(): outer loops
  // counter-clockwise, holes clockwise.
  std::vector<std::vector<Eigen::Vector2d>> loops;
  std::vector<int> first_line;  // source line of each loop's first vertex (0 when not from a file)

  double area() const;       // the enclosed area (even-odd)
  double perimeter() const;  // total length of every loop
  Eigen::Vector2d bbox_min() const;
  Eigen::Vector2d bbox_max() const;
};

// Parses outline text; `name` is used in error messages ("name:line: message").
// Returns false with *error set on bad input. The result is validated and normalized.
bool parse_outline(std::string_view text, const std::string& name, Outline& out, std::string* error);
bool read_outline(const std::string& path, Outline& out, std::string* error);

// Checks that every loop has >= 3 vertices and a non-zero area and that no two edges (of
// the same or different loops) intersect except consecutive edges at their shared vertex;
// orients loops by nesting depth (even depth counter-clockwise). false with *error otherwise.
bool normalize(Outline& o, const std::string& name, std::string* error);

// Moves the outline so that its bounding box is centred on the origin (spec: shapes are
// centred on the origin).
void centre(Outline& o);

// Analytic outlines, sampled at about `spacing` along the boundary (at least 8 vertices for
// curves; a rectangle keeps its corners exactly).
Outline disk_outline(double radius, double spacing);
Outline ellipse_outline(double rx, double ry, double spacing);
Outline rect_outline(double width, double height, double spacing);

// Even-odd point-in-outline test (points on an edge count as either).
bool contains(const Outline& o, const Eigen::Vector2d& p);

}  // namespace sds::mesh
