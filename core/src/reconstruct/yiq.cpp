#include "aspect/reconstruct/yiq.h"

namespace aspect::reconstruct {
namespace {

const Mat3& rgbToYiqMatrix() {
  static const Mat3 m = (Mat3() << 0.299, 0.587, 0.114,   //
                         0.595716, -0.274453, -0.321263,  //
                         0.211456, -0.522591, 0.311135)
                            .finished();
  return m;
}

}  // namespace

Vec3 rgbToYiq(const Vec3& rgb) {
  return rgbToYiqMatrix() * rgb;
}

Vec3 yiqToRgb(const Vec3& yiq) {
  static const Mat3 inverse = rgbToYiqMatrix().inverse();
  return inverse * yiq;
}

}  // namespace aspect::reconstruct
