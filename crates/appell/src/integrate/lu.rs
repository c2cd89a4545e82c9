//! Dense LU factorizations with partial pivoting on preallocated storage (real and
//! complex), used by the implicit stepper. Row-major, in place, allocation-free.
#![allow(clippy::needless_range_loop)]

/// Marker for an exactly singular matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Singular;

/// Real LU: `a` (n*n, row-major) is overwritten by L\U, `piv` by the row permutation.
pub(crate) fn lu_real(a: &mut [f64], piv: &mut [usize], n: usize) -> Result<(), Singular> {
    for k in 0..n {
        let mut p = k;
        let mut maxv = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > maxv {
                maxv = v;
                p = i;
            }
        }
        piv[k] = p;
        if maxv == 0.0 || !maxv.is_finite() {
            return Err(Singular);
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let l = a[i * n + k] * inv;
            a[i * n + k] = l;
            if l != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= l * a[k * n + j];
                }
            }
        }
    }
    Ok(())
}

/// Solves `A x = b` in place with the factors of [`lu_real`].
pub(crate) fn solve_real(a: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
}

/// Complex LU on split storage (`re`, `im`, each n*n row-major).
pub(crate) fn lu_complex(
    re: &mut [f64],
    im: &mut [f64],
    piv: &mut [usize],
    n: usize,
) -> Result<(), Singular> {
    for k in 0..n {
        let mut p = k;
        let mut maxv = re[k * n + k].abs() + im[k * n + k].abs();
        for i in k + 1..n {
            let v = re[i * n + k].abs() + im[i * n + k].abs();
            if v > maxv {
                maxv = v;
                p = i;
            }
        }
        piv[k] = p;
        if maxv == 0.0 || !maxv.is_finite() {
            return Err(Singular);
        }
        if p != k {
            for j in 0..n {
                re.swap(k * n + j, p * n + j);
                im.swap(k * n + j, p * n + j);
            }
        }
        let (pr, pi) = (re[k * n + k], im[k * n + k]);
        let d = pr * pr + pi * pi;
        let (ir, ii) = (pr / d, -pi / d);
        for i in k + 1..n {
            let (ar, ai) = (re[i * n + k], im[i * n + k]);
            let lr = ar * ir - ai * ii;
            let li = ar * ii + ai * ir;
            re[i * n + k] = lr;
            im[i * n + k] = li;
            if lr != 0.0 || li != 0.0 {
                for j in k + 1..n {
                    let (ur, ui) = (re[k * n + j], im[k * n + j]);
                    re[i * n + j] -= lr * ur - li * ui;
                    im[i * n + j] -= lr * ui + li * ur;
                }
            }
        }
    }
    Ok(())
}

/// Solves the complex system with the factors of [`lu_complex`]; `br + i bi` in place.
pub(crate) fn solve_complex(
    re: &[f64],
    im: &[f64],
    piv: &[usize],
    n: usize,
    br: &mut [f64],
    bi: &mut [f64],
) {
    for k in 0..n {
        br.swap(k, piv[k]);
        bi.swap(k, piv[k]);
    }
    for i in 0..n {
        let (mut sr, mut si) = (br[i], bi[i]);
        for j in 0..i {
            let (lr, li) = (re[i * n + j], im[i * n + j]);
            sr -= lr * br[j] - li * bi[j];
            si -= lr * bi[j] + li * br[j];
        }
        br[i] = sr;
        bi[i] = si;
    }
    for i in (0..n).rev() {
        let (mut sr, mut si) = (br[i], bi[i]);
        for j in i + 1..n {
            let (ur, ui) = (re[i * n + j], im[i * n + j]);
            sr -= ur * br[j] - ui * bi[j];
            si -= ur * bi[j] + ui * br[j];
        }
        let (dr, di) = (re[i * n + i], im[i * n + i]);
        let d = dr * dr + di * di;
        br[i] = (sr * dr + si * di) / d;
        bi[i] = (si * dr - sr * di) / d;
    }
}
