!  The forced Duffing oscillator of studies/duffing_frf.toml for AUTO-07p (the side-by-side
!  timing of issue 12): x'' + 0.05 x' + x + 0.5 x^3 = 0.2 cos(omega t), made autonomous by a
!  harmonic oscillator (u3, u4) whose stable limit cycle is (sin omega t, cos omega t), the
!  standard way AUTO continues periodically forced systems. PAR(1) = omega, PAR(11) = period.

SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
  DOUBLE PRECISION :: w, r
  w = PAR(1)
  r = U(3)**2 + U(4)**2
  F(1) = U(2)
  F(2) = -0.05d0*U(2) - U(1) - 0.5d0*U(1)**3 + 0.2d0*U(4)
  F(3) = U(3) + w*U(4) - U(3)*r
  F(4) = -w*U(3) + U(4) - U(4)*r
END SUBROUTINE FUNC

!  The start at omega = 0.5: the linear steady response X = f / (k - w^2 + i c w), from which
!  AUTO's Newton converges onto the (weakly nonlinear) orbit.
SUBROUTINE STPNT(NDIM,U,PAR,T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  DOUBLE PRECISION, PARAMETER :: TPI = 6.283185307179586d0
  DOUBLE PRECISION :: w, a, b, d, xr, xi, th
  w = 0.5d0
  PAR(1) = w
  PAR(11) = TPI/w
  a = 1.d0 - w*w
  b = 0.05d0*w
  d = a*a + b*b
  xr = 0.2d0*a/d
  xi = -0.2d0*b/d
  th = TPI*T
  U(1) = xr*COS(th) - xi*SIN(th)
  U(2) = w*(-xr*SIN(th) - xi*COS(th))
  U(3) = SIN(th)
  U(4) = COS(th)
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND

SUBROUTINE ICND
END SUBROUTINE ICND

SUBROUTINE FOPT
END SUBROUTINE FOPT

SUBROUTINE PVLS
END SUBROUTINE PVLS
