#include "aspect/scene/environment.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace aspect::scene {
namespace {

const Panel* find(const std::vector<Panel>& panels, const std::string& name) {
  for (const Panel& p : panels)
    if (p.name == name) return &p;
  return nullptr;
}

Vec3 centre(const Panel& p) {
  return p.at(0.5, 0.5);
}

TEST(PaperRoom, HasWhatFigure11Has) {
  const EnvironmentDescription room = paperRoom();
  const auto& panels = room.panels;
  double brightestDiffuse = 0.0;
  for (const Panel& p : panels)
    if (p.kind == Panel::Kind::Diffuse)
      brightestDiffuse = std::max(brightestDiffuse, p.colour.maxCoeff());
  // Two very bright windows at one end (the far wall, z = -7).
  for (const char* name : {"left window", "right window"}) {
    const Panel* w = find(panels, name);
    ASSERT_NE(w, nullptr) << name;
    EXPECT_EQ(w->kind, Panel::Kind::Emitter);
    EXPECT_GT(w->colour.minCoeff(), 10.0) << "far brighter than any surface's white (1)";
    EXPECT_LT(centre(*w).z(), -6.9);
  }
  for (const char* name : {"overhead light", "left floor lamp", "right floor lamp"}) {
    const Panel* l = find(panels, name);
    ASSERT_NE(l, nullptr) << name;
    EXPECT_EQ(l->kind, Panel::Kind::Emitter);
    EXPECT_GT(l->normal().dot((Vec3::Zero() - centre(*l)).normalized()), 0.5)
        << name << " shines at the object";
  }
  EXPECT_GT(centre(*find(panels, "overhead light")).y(), 4.0);
  EXPECT_LT(find(panels, "left floor lamp")->at(0.5, 0.5).y(), -2.0);
  // Textured floor and one textured wall; every wall, floor and ceiling faces into the room.
  EXPECT_NE(find(panels, "floor")->pattern, Pattern::Plain);
  EXPECT_NE(find(panels, "patterned wall")->pattern, Pattern::Plain);
  for (const char* name :
       {"floor", "ceiling", "patterned wall", "right wall", "window wall", "back wall"}) {
    const Panel* p = find(panels, name);
    ASSERT_NE(p, nullptr) << name;
    EXPECT_GT(p->normal().dot(Vec3::Zero() - centre(*p)), 0) << name << " faces the room";
  }
  auto scene = PanelScene::create(panels);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  // A mirror under the object; something (a frond) overhanging it.
  const auto below = scene->intersect(Vec3::Zero(), -Vec3::UnitY(), 0, 1e9);
  ASSERT_TRUE(below.has_value());
  EXPECT_EQ(panels[below->panel].kind, Panel::Kind::Mirror);
  EXPECT_TRUE(below->front);
  // Of the rays up from the object within 30 degrees of vertical, a good part meet the palm.
  int overhung = 0;
  const int upward = 100;
  for (int i = 0; i < upward; ++i) {
    const double r = 0.5 * std::sqrt((i + 0.5) / upward), phi = i * 2.39996;
    const Vec3 d = Vec3(r * std::cos(phi), 1.0, r * std::sin(phi)).normalized();
    const auto above = scene->intersect(Vec3::Zero(), d, 0, 1e9);
    ASSERT_TRUE(above.has_value());
    const std::string& name = panels[above->panel].name;
    overhung += (name == "frond" || name == "trunk") && above->t < 3.0;
  }
  EXPECT_GT(overhung, upward / 5);
  // The room is closed: rays from the object in many directions all hit something.
  for (int i = 0; i < 200; ++i) {
    const double z = 1 - 2 * (i + 0.5) / 200, phi = i * 2.39996;
    const Vec3 d(std::sqrt(1 - z * z) * std::cos(phi), z, std::sqrt(1 - z * z) * std::sin(phi));
    EXPECT_TRUE(scene->intersect(Vec3::Zero(), d, 0, 1e9).has_value()) << d.transpose();
  }
}

TEST(PanelScene, HitsGiveTheParameterAndSide) {
  Panel p;
  p.name = "card";
  p.origin = Vec3(1, 2, 3);
  p.edgeU = Vec3(2, 0, 0);
  p.edgeV = Vec3(0, 4, 0);  // normal +z
  auto scene = PanelScene::create({p});
  ASSERT_TRUE(scene.ok());
  const Vec3 target = p.at(0.25, 0.75);
  const auto front = scene->intersect(target + Vec3(0, 0, 5), -Vec3::UnitZ(), 0, 100);
  ASSERT_TRUE(front.has_value());
  EXPECT_NEAR(front->t, 5.0, 1e-5);
  EXPECT_NEAR(front->u, 0.25, 1e-6);
  EXPECT_NEAR(front->v, 0.75, 1e-6);
  EXPECT_TRUE(front->front);
  const auto back = scene->intersect(target - Vec3(0, 0, 5), Vec3::UnitZ(), 0, 100);
  ASSERT_TRUE(back.has_value());
  EXPECT_FALSE(back->front);
  EXPECT_FALSE(scene->intersect(target + Vec3(0, 0, 5), -Vec3::UnitZ(), 0, 4.9).has_value());
  EXPECT_TRUE(scene->occluded(target + Vec3(0, 0, 5), -Vec3::UnitZ(), 0, 100));
  EXPECT_FALSE(scene->occluded(target + Vec3(0, 0, 5), Vec3::UnitZ(), 0, 100));
}

TEST(PanelScene, RefusesBrokenPanelsByName) {
  Panel p;
  p.name = "window";
  p.edgeV = 2 * p.edgeU;
  auto zero = PanelScene::create({p});
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("'window'"), std::string::npos) << zero.error().message;
  Panel q;
  q.name = "lamp";
  q.origin.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(PanelScene::create({q}).ok());
  Panel r;
  r.name = "light";
  r.kind = Panel::Kind::Emitter;
  r.lightSamples = 0;
  EXPECT_FALSE(PanelScene::create({r}).ok());
}

TEST(Patterns, StayInUnitRangeAndVary) {
  for (Pattern pattern : {Pattern::Plain, Pattern::FloorTiles, Pattern::WallPanels, Pattern::Bark,
                          Pattern::Frond, Pattern::Checker}) {
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const Vec3 c = patternColour(pattern, i / 13.0, j / 17.0);
        ASSERT_TRUE((c.array() >= 0).all() && (c.array() <= 1).all());
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
    if (pattern != Pattern::Plain) {
      EXPECT_GT((hi - lo).maxCoeff(), 0.2);
    }
  }
}

}  // namespace
}  // namespace aspect::scene
