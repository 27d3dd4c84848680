/* The robot's model library as libfranka 0.9.2 downloads it with LoadModelLibrary and resolves it
 * (the 30 functions of libfranka's src/libfcimodels.h, column-major outputs), computed from the
 * project's Panda: the joint origins and inertials of franka_description's panda.urdf (the file
 * the project ships in ros1_wrapper/urdf/ and physics/ converts for MuJoCo).
 *
 * Exact (to rounding) for that URDF: every transform O_T_Jk, every Jacobian (zero and body
 * frame), the rigid-body mass matrix, Coriolis/centrifugal vector and gravity vector of the seven
 * links plus the Franka Hand (hand and both fingers at the open width, fixed) plus the load
 * (recursive Newton-Euler over the URDF's inertials).
 * Approximate against a real Panda: the URDF's inertials are franka_description's estimates, not
 * Franka's identified parameters; no rotor inertia, friction or elasticity (the robot's own
 * library leaves friction out too); the fingers are a rigid part of the hand.
 *
 * Frames (libfranka's Frame enum): J1..J7 are panda_link1..7 (the Craig frames of the DH table),
 * J8 the flange (panda_link8, 0.107 m along J7's z), J9 = J8 * F_T_EE. Jacobians are 6x7,
 * column-major, rows v (3) then omega (3); "O_" in the base frame, "Ji_" in frame i itself. */

#include <math.h>
#include <string.h>

#define EXPORT __attribute__((visibility("default")))

/* panda.urdf, joints 1..7: origin xyz, roll (their rpy is (roll, 0, 0)). */
static const double kJointXyz[7][3] = {{0, 0, 0.333}, {0, 0, 0},     {0, -0.316, 0}, {0.0825, 0, 0},
                                       {-0.0825, 0.384, 0}, {0, 0, 0}, {0.088, 0, 0}};
static const double kJointRoll[7] = {0, -M_PI_2, M_PI_2, M_PI_2, -M_PI_2, M_PI_2, M_PI_2};
static const double kFlangeZ = 0.107;

/* panda.urdf inertials of panda_link1..7: mass, centre of mass, inertia about it (ixx iyy izz ixy
 * ixz iyz), each in its link frame. */
static const double kMass[7] = {4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522};
static const double kCom[7][3] = {{0.003875, 0.002081, -0.04762},   {-0.003141, -0.02872, 0.003495},
                                  {2.7518e-02, 3.9252e-02, -6.6502e-02}, {-5.317e-02, 1.04419e-01, 2.7454e-02},
                                  {-1.1953e-02, 4.1065e-02, -3.8437e-02}, {6.0149e-02, -1.4117e-02, -1.0517e-02},
                                  {1.0517e-02, -4.252e-03, 6.1597e-02}};
static const double kInertia[7][6] = {
    {0.70337, 0.70661, 0.009117, -0.000139, 0.006772, 0.019169},
    {0.007962, 0.02811, 0.025995, -0.003925, 0.010254, 0.000704},
    {0.037242, 0.036155, 0.01083, -0.004761, -0.011396, -0.012805},
    {0.025853, 0.019552, 0.028323, 0.007796, -0.001332, 0.008641},
    {0.035549, 0.029474, 0.008627, -0.002117, -0.004037, 0.000229},
    {0.001964, 0.004354, 0.005433, 0.000109, -0.001158, 0.000341},
    {0.012516, 0.010027, 0.004815, -0.000428, -0.001196, -0.000741}};

/* The Franka Hand in the flange frame (panda_hand_joint: yaw -pi/4): the hand's inertial and the
 * two fingers (0.015 kg each, 0.0584 m along z, at +-0.04 m, the open width, on the hand's y). */
static const double kHandYaw = -M_PI_4;
static const double kHandMass = 0.73;
static const double kHandCom[3] = {-0.01, 0, 0.03}; /* in the hand frame */
static const double kHandInertia[3] = {0.001, 0.0025, 0.0017};
static const double kFingerMass = 0.015;
static const double kFingerZ = 0.0584;
static const double kFingerY = 0.04;
static const double kFingerInertia[3] = {2.375e-06, 2.375e-06, 7.5e-07};

typedef struct {
  double R[9]; /* row-major */
  double p[3];
} Tf;

static void tf_mul(const Tf* a, const Tf* b, Tf* out) {
  Tf r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r.R[3 * i + j] = a->R[3 * i] * b->R[j] + a->R[3 * i + 1] * b->R[3 + j] + a->R[3 * i + 2] * b->R[6 + j];
    }
    r.p[i] = a->R[3 * i] * b->p[0] + a->R[3 * i + 1] * b->p[1] + a->R[3 * i + 2] * b->p[2] + a->p[i];
  }
  *out = r;
}

/* Parent -> child of joint i at angle q: Trans(xyz) Rx(roll) Rz(q). */
static void joint_tf(int i, double q, Tf* t) {
  const double cr = cos(kJointRoll[i]), sr = sin(kJointRoll[i]), cq = cos(q), sq = sin(q);
  const double R[9] = {cq, -sq, 0, cr * sq, cr * cq, -sr, sr * sq, sr * cq, cr};
  memcpy(t->R, R, sizeof R);
  memcpy(t->p, kJointXyz[i], sizeof t->p);
}

static void tf_from_colmajor(const double m[16], Tf* t) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t->R[3 * i + j] = m[4 * j + i];
    t->p[i] = m[12 + i];
  }
}

static void tf_to_colmajor(const Tf* t, double m[16]) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[4 * j + i] = t->R[3 * i + j];
    m[12 + i] = t->p[i];
    m[4 * i + 3] = 0.0;
  }
  m[15] = 1.0;
}

/* O_T_J1..O_T_J8 into frames[0..7]. */
static void chain(const double q[7], Tf frames[8]) {
  Tf t;
  for (int i = 0; i < 7; ++i) {
    joint_tf(i, q[i], &t);
    if (i == 0) {
      frames[0] = t;
    } else {
      tf_mul(&frames[i - 1], &t, &frames[i]);
    }
  }
  const Tf flange = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, kFlangeZ}};
  tf_mul(&frames[6], &flange, &frames[7]);
}

/* The zero Jacobian of a point of frame `target` (0-based frame index; 7 = flange) moved by the
 * joints up to min(target, 6), optionally rotated into the target frame (body Jacobian). */
static void jacobian(const Tf frames[8], const Tf* target, int last_joint, int body, double out[42]) {
  memset(out, 0, 42 * sizeof(double));
  for (int j = 0; j <= last_joint; ++j) {
    const double* z = (double[3]){frames[j].R[2], frames[j].R[5], frames[j].R[8]};
    const double d[3] = {target->p[0] - frames[j].p[0], target->p[1] - frames[j].p[1], target->p[2] - frames[j].p[2]};
    double col[6] = {z[1] * d[2] - z[2] * d[1], z[2] * d[0] - z[0] * d[2], z[0] * d[1] - z[1] * d[0], z[0], z[1], z[2]};
    if (body) {
      double b[6];
      for (int k = 0; k < 3; ++k) {
        b[k] = target->R[k] * col[0] + target->R[3 + k] * col[1] + target->R[6 + k] * col[2];
        b[3 + k] = target->R[k] * col[3] + target->R[3 + k] * col[4] + target->R[6 + k] * col[5];
      }
      memcpy(col, b, sizeof b);
    }
    memcpy(out + 6 * j, col, sizeof col);
  }
}

static void ee_frame(const double q[7], const double F_T_EE[16], Tf frames[8], Tf* ee) {
  chain(q, frames);
  Tf f_t_ee;
  tf_from_colmajor(F_T_EE, &f_t_ee);
  tf_mul(&frames[7], &f_t_ee, ee);
}

#define FRAME_FUNCS(k)                                                      \
  EXPORT void O_T_J##k(const double q[7], double out[16]) {                 \
    Tf f[8];                                                                \
    chain(q, f);                                                            \
    tf_to_colmajor(&f[(k)-1], out);                                         \
  }                                                                         \
  EXPORT void O_J_J##k(const double q[7], double out[42]) {                 \
    Tf f[8];                                                                \
    chain(q, f);                                                            \
    jacobian(f, &f[(k)-1], (k) > 7 ? 6 : (k)-1, 0, out);                    \
  }                                                                         \
  EXPORT void Ji_J_J##k(const double q[7], double out[42]) {                \
    Tf f[8];                                                                \
    chain(q, f);                                                            \
    jacobian(f, &f[(k)-1], (k) > 7 ? 6 : (k)-1, 1, out);                    \
  }

EXPORT void O_T_J1(const double q[7], double out[16]) {
  Tf f[8];
  chain(q, f);
  tf_to_colmajor(&f[0], out);
}
/* Joint 1's Jacobians do not depend on q: its axis is the base's z through the origin of J1. */
EXPORT void O_J_J1(double out[42]) {
  memset(out, 0, 42 * sizeof(double));
  out[5] = 1.0;
}
EXPORT void Ji_J_J1(double out[42]) {
  memset(out, 0, 42 * sizeof(double));
  out[5] = 1.0;
}
FRAME_FUNCS(2)
FRAME_FUNCS(3)
FRAME_FUNCS(4)
FRAME_FUNCS(5)
FRAME_FUNCS(6)
FRAME_FUNCS(7)
FRAME_FUNCS(8)

EXPORT void O_T_J9(const double q[7], const double F_T_EE[16], double out[16]) {
  Tf f[8], ee;
  ee_frame(q, F_T_EE, f, &ee);
  tf_to_colmajor(&ee, out);
}
EXPORT void O_J_J9(const double q[7], const double F_T_EE[16], double out[42]) {
  Tf f[8], ee;
  ee_frame(q, F_T_EE, f, &ee);
  jacobian(f, &ee, 6, 0, out);
}
EXPORT void Ji_J_J9(const double q[7], const double F_T_EE[16], double out[42]) {
  Tf f[8], ee;
  ee_frame(q, F_T_EE, f, &ee);
  jacobian(f, &ee, 6, 1, out);
}

/* ---- dynamics: recursive Newton-Euler over links 1..7, link 7 carrying hand and load ---- */

typedef struct {
  double m, c[3], I[9]; /* mass, centre of mass, inertia about the centre of mass (row-major), link frame */
} Body;

static void add_mass(Body* b, double m, const double c[3], const double I_c[9]) {
  /* Composite of b and a point-mass-with-inertia (m at c with inertia I_c about c): parallel axis. */
  if (m <= 0.0) return;
  const double M = b->m + m;
  double c_new[3];
  for (int k = 0; k < 3; ++k) c_new[k] = (b->m * b->c[k] + m * c[k]) / M;
  double I[9];
  Body parts[2] = {*b, {m, {c[0], c[1], c[2]}, {0}}};
  memcpy(parts[1].I, I_c, 9 * sizeof(double));
  memset(I, 0, sizeof I);
  for (int p = 0; p < 2; ++p) {
    const double d[3] = {parts[p].c[0] - c_new[0], parts[p].c[1] - c_new[1], parts[p].c[2] - c_new[2]};
    const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) I[3 * i + j] += parts[p].I[3 * i + j] + parts[p].m * ((i == j ? dd : 0.0) - d[i] * d[j]);
    }
  }
  b->m = M;
  memcpy(b->c, c_new, sizeof c_new);
  memcpy(b->I, I, sizeof I);
}

static void bodies(const double I_load[9], double m_load, const double F_x_Cload[3], Body out[7]) {
  for (int i = 0; i < 7; ++i) {
    const double* in = kInertia[i];
    const Body b = {kMass[i], {kCom[i][0], kCom[i][1], kCom[i][2]}, {in[0], in[3], in[4], in[3], in[1], in[5], in[4], in[5], in[2]}};
    out[i] = b;
  }
  /* Hand frame in link 7: z + 0.107 (flange), yaw -pi/4. */
  const double cy = cos(kHandYaw), sy = sin(kHandYaw);
  const double Rh[9] = {cy, -sy, 0, sy, cy, 0, 0, 0, 1};
  double c[3], I[9];
  /* hand */
  const double hand_c[3] = {kHandCom[0], kHandCom[1], kHandCom[2]};
  const double hand_I[3] = {kHandInertia[0], kHandInertia[1], kHandInertia[2]};
  for (int part = 0; part < 3; ++part) {
    double pc[3], pI[3], m;
    if (part == 0) {
      memcpy(pc, hand_c, sizeof pc);
      memcpy(pI, hand_I, sizeof pI);
      m = kHandMass;
    } else {
      pc[0] = 0.0;
      pc[1] = part == 1 ? kFingerY : -kFingerY;
      pc[2] = kFingerZ;
      memcpy(pI, kFingerInertia, sizeof pI);
      m = kFingerMass;
    }
    for (int i = 0; i < 3; ++i) c[i] = Rh[3 * i] * pc[0] + Rh[3 * i + 1] * pc[1] + Rh[3 * i + 2] * pc[2] + (i == 2 ? kFlangeZ : 0.0);
    /* R diag(pI) R^T */
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) I[3 * i + j] = Rh[3 * i] * pI[0] * Rh[3 * j] + Rh[3 * i + 1] * pI[1] * Rh[3 * j + 1] + Rh[3 * i + 2] * pI[2] * Rh[3 * j + 2];
    }
    add_mass(&out[6], m, c, I);
  }
  /* The load: given in the flange frame (same axes as link 7). */
  if (m_load > 0.0) {
    const double lc[3] = {F_x_Cload[0], F_x_Cload[1], F_x_Cload[2] + kFlangeZ};
    double lI[9];
    if (I_load) {
      /* column-major 3x3 from libfranka; symmetric anyway */
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) lI[3 * i + j] = I_load[3 * j + i];
      }
    } else {
      memset(lI, 0, sizeof lI);
    }
    add_mass(&out[6], m_load, lc, lI);
  }
}

static void cross(const double a[3], const double b[3], double out[3]) {
  const double r[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  memcpy(out, r, sizeof r);
}

static void mat_vec(const double R[9], const double v[3], double out[3]) {
  const double r[3] = {R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
                       R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
  memcpy(out, r, sizeof r);
}

static void mat_t_vec(const double R[9], const double v[3], double out[3]) {
  const double r[3] = {R[0] * v[0] + R[3] * v[1] + R[6] * v[2], R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
                       R[2] * v[0] + R[5] * v[1] + R[8] * v[2]};
  memcpy(out, r, sizeof r);
}

/* tau = M(q) qdd + C(q, qd) qd + g(q), with the base accelerating at -gravity_O (RNEA). */
static void rnea(const Body b[7], const double q[7], const double qd[7], const double qdd[7], const double gravity_O[3],
                 double tau[7]) {
  Tf t[7];
  double w[7][3], wd[7][3], a[7][3], F[7][3], N[7][3];
  double w_p[3] = {0, 0, 0}, wd_p[3] = {0, 0, 0};
  double a_p[3] = {-gravity_O[0], -gravity_O[1], -gravity_O[2]};
  for (int i = 0; i < 7; ++i) {
    joint_tf(i, q[i], &t[i]);
    double tmp[3], tmp2[3];
    /* origin acceleration of frame i in the parent's axes, then rotated into frame i */
    cross(w_p, t[i].p, tmp);
    cross(w_p, tmp, tmp2);
    cross(wd_p, t[i].p, tmp);
    const double ap[3] = {a_p[0] + tmp[0] + tmp2[0], a_p[1] + tmp[1] + tmp2[1], a_p[2] + tmp[2] + tmp2[2]};
    mat_t_vec(t[i].R, ap, a[i]);
    double wr[3], wdr[3];
    mat_t_vec(t[i].R, w_p, wr);
    mat_t_vec(t[i].R, wd_p, wdr);
    const double zq[3] = {0, 0, qd[i]};
    cross(wr, zq, tmp);
    for (int k = 0; k < 3; ++k) {
      w[i][k] = wr[k] + zq[k];
      wd[i][k] = wdr[k] + tmp[k] + (k == 2 ? qdd[i] : 0.0);
    }
    /* centre-of-mass acceleration, force and moment */
    double ac[3];
    cross(wd[i], b[i].c, tmp);
    cross(w[i], b[i].c, tmp2);
    cross(w[i], tmp2, ac);
    for (int k = 0; k < 3; ++k) F[i][k] = b[i].m * (a[i][k] + tmp[k] + ac[k]);
    double Iw[3], Iwd[3];
    mat_vec(b[i].I, w[i], Iw);
    mat_vec(b[i].I, wd[i], Iwd);
    cross(w[i], Iw, tmp);
    for (int k = 0; k < 3; ++k) N[i][k] = Iwd[k] + tmp[k];
    memcpy(w_p, w[i], sizeof w_p);
    memcpy(wd_p, wd[i], sizeof wd_p);
    memcpy(a_p, a[i], sizeof a_p);
  }
  double f[3] = {0, 0, 0}, n[3] = {0, 0, 0};
  for (int i = 6; i >= 0; --i) {
    double fc[3], nc[3], tmp[3], tmp2[3];
    if (i < 6) {
      mat_vec(t[i + 1].R, f, fc); /* child's force in frame i */
      mat_vec(t[i + 1].R, n, nc);
      cross(t[i + 1].p, fc, tmp2);
    } else {
      memset(fc, 0, sizeof fc);
      memset(nc, 0, sizeof nc);
      memset(tmp2, 0, sizeof tmp2);
    }
    cross(b[i].c, F[i], tmp);
    for (int k = 0; k < 3; ++k) {
      n[k] = N[i][k] + nc[k] + tmp[k] + tmp2[k];
      f[k] = F[i][k] + fc[k];
    }
    tau[i] = n[2];
  }
}

static const double kZero7[7] = {0, 0, 0, 0, 0, 0, 0};
static const double kNoGravity[3] = {0, 0, 0};

EXPORT void M_NE(const double q[7], const double I_load[9], double m_load, const double F_x_Cload[3], double out[49]) {
  Body b[7];
  bodies(I_load, m_load, F_x_Cload, b);
  for (int j = 0; j < 7; ++j) {
    double e[7] = {0, 0, 0, 0, 0, 0, 0};
    e[j] = 1.0;
    rnea(b, q, kZero7, e, kNoGravity, out + 7 * j); /* column j, column-major */
  }
}

EXPORT void c_NE(const double q[7], const double dq[7], const double I_load[9], double m_load,
                 const double F_x_Cload[3], double out[7]) {
  Body b[7];
  bodies(I_load, m_load, F_x_Cload, b);
  rnea(b, q, dq, kZero7, kNoGravity, out);
}

EXPORT void g_NE(const double q[7], const double g_earth[3], double m_load, const double F_x_Cload[3], double out[7]) {
  Body b[7];
  bodies(NULL, m_load, F_x_Cload, b);
  rnea(b, q, kZero7, kZero7, g_earth, out);
}
