//! Dense LU factorisation with partial pivoting (faer), allocation-free
//! after construction.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{MatMut, MatRef, Par};

/// An LU factorisation of an `n × n` matrix held in a reusable workspace.
pub struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
    buf: MemBuffer,
}

impl std::fmt::Debug for DenseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseLu").field("n", &self.n).finish()
    }
}

impl DenseLu {
    /// Workspace for `n × n` matrices.
    pub fn new(n: usize) -> Self {
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()),
            solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
        ]);
        DenseLu {
            n,
            lu: vec![0.0; n * n],
            fwd: vec![0; n],
            bwd: vec![0; n],
            buf: MemBuffer::new(req),
        }
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The matrix storage (column-major), to be filled before [`factor`](Self::factor).
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.lu
    }

    /// Factorises the matrix in place. faer's partial-pivot LU does not report
    /// singularity; callers check solutions for non-finite values.
    pub fn factor(&mut self) {
        let n = self.n;
        let a = MatMut::from_column_major_slice_mut(&mut self.lu, n, n);
        factor::lu_in_place(
            a,
            &mut self.fwd,
            &mut self.bwd,
            Par::Seq,
            MemStack::new(&mut self.buf),
            Default::default(),
        );
    }

    /// Solves `A x = b` in place.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        let n = self.n;
        assert_eq!(rhs.len(), n);
        let lu = MatRef::from_column_major_slice(&self.lu, n, n);
        let perm = PermRef::new_checked(&self.fwd, &self.bwd, n);
        let b = MatMut::from_column_major_slice_mut(rhs, n, 1);
        solve::solve_in_place(lu, lu, perm, b, Par::Seq, MemStack::new(&mut self.buf));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_system() {
        let mut lu = DenseLu::new(3);
        // column-major [[2,1,0],[1,3,1],[0,1,4]]
        lu.matrix_mut()
            .copy_from_slice(&[2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0]);
        lu.factor();
        let mut b = [3.0, 5.0, 5.0]; // solution [1,1,1]
        lu.solve(&mut b);
        for v in b {
            assert!((v - 1.0).abs() < 1e-14);
        }
    }
}
