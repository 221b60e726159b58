#pragma once
// The iBUG-68 landmark numbering (the 300-W annotation dlib's model follows), once: how
// many points there are and which run of numbers is which part of the face. "Left" and
// "right" are the subject's own (the left eye, 42-47, is on the image's right).

namespace myoface {

/// Points in the iBUG-68 scheme.
constexpr int kIbugPoints = 68;

/// A run of iBUG numbers, [first, end).
struct IbugRange {
  int first;
  int end;
  constexpr int size() const { return end - first; }
  constexpr int last() const { return end - 1; }
  constexpr bool contains(int i) const { return i >= first && i < end; }
};

constexpr IbugRange kIbugJaw{0, 17};          ///< jaw line, subject's right ear to left
constexpr IbugRange kIbugBrowRight{17, 22};   ///< right eyebrow, outer to inner
constexpr IbugRange kIbugBrowLeft{22, 27};    ///< left eyebrow, inner to outer
constexpr IbugRange kIbugNoseBridge{27, 31};  ///< nose bridge, top to tip
constexpr IbugRange kIbugNoseBase{31, 36};    ///< nostrils, right to left
constexpr IbugRange kIbugEyeRight{36, 42};    ///< right eye, from the outer corner (36; inner 39)
constexpr IbugRange kIbugEyeLeft{42, 48};     ///< left eye, from the inner corner (42; outer 45)
constexpr IbugRange kIbugMouthOuter{48,
                                    60};  ///< outer lip contour from the right corner (48; left 54)
constexpr IbugRange kIbugMouthInner{60,
                                    68};  ///< inner lip contour from the right corner (60; left 64)

/// Both eyes, 36..47, and the whole mouth, 48..67.
constexpr IbugRange kIbugEyes{kIbugEyeRight.first, kIbugEyeLeft.end};
constexpr IbugRange kIbugMouth{kIbugMouthOuter.first, kIbugMouthInner.end};

}  // namespace myoface
