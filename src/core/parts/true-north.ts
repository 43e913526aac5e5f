/**
 * From the magnetic heading to the one drawn: the declination in use (set by hand, or the
 * World Magnetic Model's at the position), and the GNSS course beside it, or instead of it in a
 * vehicle, where the compass is not to be believed.
 */
import { wrap180, wrap360 } from '../angles';
import { courseAccuracyDeg, reliableCourseDeg } from '../course';
import type { CourseMode } from '../engine-state';
import type { EngineParts } from './parts';

export interface TrueNorth {
  /** A declination set by hand, degrees east, or null (the model's is used). */
  manualDeclinationDeg: number | null;
  /** Whether a reliable GNSS course is offered beside the heading, or shown instead of it (in a vehicle). */
  courseMode: CourseMode;
}

export function createTrueNorth(courseMode: CourseMode): TrueNorth {
  return { manualDeclinationDeg: null, courseMode };
}

/** The declination in use, and the true heading with it. */
export function refreshDeclination(p: EngineParts): void {
  const st = p.state,
    manual = p.trueNorth.manualDeclinationDeg;
  if (manual !== null) {
    st.declinationDeg = manual;
    st.declinationSource = 'manual';
  } else if (st.field) {
    st.declinationDeg = st.field.declinationDeg;
    st.declinationSource = 'wmm';
  } else {
    st.declinationDeg = null;
    st.declinationSource = 'none';
  }
  refreshTrueHeading(p);
}

/** The true heading from the magnetic one, and the course beside it (or instead of it, in a vehicle). */
export function refreshTrueHeading(p: EngineParts): void {
  const st = p.state;
  st.headingDeg = st.magneticHeadingDeg === null || st.declinationDeg === null ? null : wrap360(st.magneticHeadingDeg + st.declinationDeg);
  const course = reliableCourseDeg(p.course, st.tMs);
  st.gnssCourseDeg = course;
  st.gnssSpeedMps = course === null ? null : p.course.speedMps;
  st.courseDifferenceDeg = course === null || st.headingDeg === null || st.source === 'gnss' ? null : wrap180(st.headingDeg - course);
  if (course !== null && p.trueNorth.courseMode === 'vehicle') {
    st.source = 'gnss';
    st.headingDeg = course;
    st.magneticHeadingDeg = st.declinationDeg === null ? null : wrap360(course - st.declinationDeg);
    st.accuracyDeg = courseAccuracyDeg(p.course.speedMps);
    st.noHeadingReason = null;
  } else if (st.source === 'gnss') {
    st.source = p.reference.filterSource;
  }
}
