// Writes a sample of the 3D surface outputs into a directory (a ball coloured by height, a
// two-lobe U, as binary and ASCII PLY, OBJ, PNG, and the ball's tetrahedra as VTU) and prints
// what each file must hold as one JSON object, for check_surface.py and Blender to verify.
#include "io/obj.h"
#include "io/ply.h"
#include "io/surface_picture.h"
#include "io/vtu.h"
#include "surface/output.h"
#include "tet_meshes.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

using namespace sds;

struct Written {
  std::string name;
  surface::Topology topology;
};

bool check(const io::Result& r) {
  if (!r) std::fprintf(stderr, "%s\n", r.message().c_str());
  return r.ok();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  std::vector<Written> written;
  surface::SurfaceBuilder builder;

  // A ball of 6³ cubes (radius 3), coloured by a smooth "protein" of height.
  const test::TetBody ball = test::ball_body(6, 3.0);
  std::vector<double> protein(ball.size());
  for (std::size_t v = 0; v < ball.size(); ++v) protein[v] = 0.5 + 0.5 * std::tanh(ball.z[v] + 0.5 * ball.x[v]);
  if (!builder.build({ball.x, ball.y, ball.z, ball.tets, ball.radius, protein})) {
    std::fprintf(stderr, "%s\n", builder.error().c_str());
    return 1;
  }
  io::SurfaceFrame frame;
  surface::to_frame(builder.surface(), 40, 2.0, "Bicoid", frame);
  const surface::Topology ball_topology = surface::topology(builder.surface());
  if (!check(io::write_ply(frame, out / "ball.ply"))) return 1;
  if (!check(io::write_ply(frame, out / "ball_ascii.ply", {false}))) return 1;
  if (!check(io::write_obj(frame, out / "ball.obj"))) return 1;
  io::SurfacePictureOptions picture;
  picture.title = "sample: ball coloured by Bicoid";
  if (!check(io::write_surface_png(frame, out / "ball.png", picture))) return 1;
  written.push_back({"ball.ply", ball_topology});
  written.push_back({"ball_ascii.ply", ball_topology});
  written.push_back({"ball.obj", ball_topology});

  io::Frame tets;
  tets.dimensions = 3;
  tets.x = ball.x, tets.y = ball.y, tets.z = ball.z, tets.radius = ball.radius;
  tets.simplices = ball.tets;
  tets.point_data.push_back({"Bicoid", protein});
  if (!check(io::write_vtu(tets, out / "ball.vtu", {io::VtuEncoding::inline_base64}))) return 1;

  // The two-lobe U, uncoloured, written through SurfaceOutput (frames/step_000003.ply).
  const test::TetBody u = test::u_body(test::UShape{}, 1.0);
  surface::SurfaceOutput output(out, {true, false, true});
  if (!check(output.write({u.x, u.y, u.z, u.tets, u.radius, {}}, 3, 0.15))) return 1;
  written.push_back({"frames/step_000003.ply", surface::topology(output.builder().surface())});

  std::printf("{\"files\": {");
  for (std::size_t i = 0; i < written.size(); ++i) {
    const surface::Topology& t = written[i].topology;
    std::printf("%s\"%s\": {\"vertices\": %zu, \"faces\": %zu, \"edges\": %zu, \"euler\": %ld, \"volume\": %.17g}",
                i ? ", " : "", written[i].name.c_str(), t.vertices, t.faces, t.edges, t.euler, t.volume);
  }
  std::printf("}, \"vtu\": {\"file\": \"ball.vtu\", \"points\": %zu, \"tets\": %zu}, \"png\": \"ball.png\"}\n",
              ball.size(), ball.tets.size());
  return 0;
}
