//! Lowering of rust-hdl binary operators: constant folding of two untyped
//! literals, shifts, `&& ||`, the full-width product, and the operators whose
//! operands are unified (`+ - & | ^` and comparisons).

use super::*;

impl Lower<'_> {
    pub(super) fn binary(
        &mut self,
        a: &VE,
        op: &VerilogOp,
        b: &VE,
        e: &VE,
    ) -> Result<Val, EmitError> {
        let va = self.expr(a)?;
        let vb = self.expr(b)?;
        if let (Val::Int(x), Val::Int(y)) = (&va, &vb) {
            return fold(op, *x, *y)
                .map(Val::Int)
                .ok_or_else(|| self.err(e, "operator on two untyped literals"));
        }
        match op {
            VerilogOp::Shl | VerilogOp::Shr => self.shift(op, va, vb, e),
            VerilogOp::LogicalAnd | VerilogOp::LogicalOr => self.logical(op, va, vb, e),
            VerilogOp::Mul => self.product(va, vb, e),
            _ => self.unified(op, va, vb, e),
        }
    }

    /// `x << k`, `x >> k` (an untyped left operand is 64 bits).
    fn shift(&mut self, op: &VerilogOp, va: Val, vb: Val, e: &VE) -> Result<Val, EmitError> {
        let x = match va {
            Val::S(x) => x,
            Val::Int(i) => self.fit_int(i, Ty::u(64), e)?,
        };
        if matches!(op, VerilogOp::Shr) {
            return Ok(Val::S(self.shr(x, vb, e)?));
        }
        let at = match vb {
            Val::Int(k) => {
                Amount::Const(usize::try_from(k).map_err(|_| self.err(e, "negative shift"))?)
            }
            Val::S(s) => Amount::Value(self.unsigned(s)),
        };
        Ok(Val::S(shl(x, &at)))
    }

    /// `&&`, `||` on two bits.
    fn logical(&mut self, op: &VerilogOp, va: Val, vb: Val, e: &VE) -> Result<Val, EmitError> {
        let (x, y) = match (va, vb) {
            (Val::S(x), Val::S(y)) if x.ty.width == 1 && y.ty.width == 1 => {
                (self.unsigned(x), self.unsigned(y))
            }
            _ => return Err(self.err(e, "`&&`/`||` need two bits")),
        };
        let bop = if matches!(op, VerilogOp::LogicalAnd) {
            BinOp::LAnd
        } else {
            BinOp::LOr
        };
        Ok(Val::S(TEx::new(
            Ex::Bin(bop, Box::new(x), Box::new(y)),
            Ty::u(1),
        )))
    }

    /// `x * y`, the full product (an untyped operand takes the other's type).
    fn product(&mut self, va: Val, vb: Val, e: &VE) -> Result<Val, EmitError> {
        let (x, y) = match (va, vb) {
            (Val::S(x), Val::S(y)) => (x, y),
            (Val::S(x), Val::Int(i)) => {
                let y = self.fit_int(i, x.ty, e)?;
                (x, y)
            }
            (Val::Int(i), Val::S(y)) => {
                let x = self.fit_int(i, y.ty, e)?;
                (x, y)
            }
            (Val::Int(_), Val::Int(_)) => unreachable!("two untyped literals are folded"),
        };
        if x.ty.signed != y.ty.signed {
            return Err(self.err(e, "operands mix signed and unsigned"));
        }
        let w = x.ty.width + y.ty.width;
        if w > 128 {
            return Err(self.err(e, "product wider than 128 bits"));
        }
        let s = x.ty.signed;
        let x = self.resize_to(x, w, s);
        let y = self.resize_to(y, w, s);
        Ok(Val::S(TEx::new(
            Ex::Bin(BinOp::Mul, Box::new(x), Box::new(y)),
            Ty {
                width: w,
                signed: s,
            },
        )))
    }

    /// `+ - & | ^` and the comparisons, on unified operands.
    fn unified(&mut self, op: &VerilogOp, va: Val, vb: Val, e: &VE) -> Result<Val, EmitError> {
        let (x, y) = self.unify(va, vb, op, e)?;
        let ty = x.ty;
        let (x, y) = (Box::new(x), Box::new(y));
        let cmp = |c| Ok(Val::S(TEx::new(Ex::Cmp(c, x.clone(), y.clone()), Ty::u(1))));
        let bin = |o| Ok(Val::S(TEx::new(Ex::Bin(o, x.clone(), y.clone()), ty)));
        match op {
            VerilogOp::Add => bin(BinOp::Add),
            VerilogOp::Sub => bin(BinOp::Sub),
            VerilogOp::BitAnd => bin(BinOp::And),
            VerilogOp::BitOr => bin(BinOp::Or),
            VerilogOp::BitXor => bin(BinOp::Xor),
            VerilogOp::Eq => cmp(CmpOp::Eq),
            VerilogOp::Ne => cmp(CmpOp::Ne),
            VerilogOp::Lt => cmp(CmpOp::Lt),
            VerilogOp::Le => cmp(CmpOp::Le),
            VerilogOp::Gt => cmp(CmpOp::Gt),
            VerilogOp::Ge => cmp(CmpOp::Ge),
            _ => unreachable!("shifts, `&&`, `||` and `*` are lowered before"),
        }
    }
}

/// `x op y` on two untyped literals (`None`: overflow or an operator that
/// needs a type).
fn fold(op: &VerilogOp, x: i128, y: i128) -> Option<i128> {
    match op {
        VerilogOp::Add => x.checked_add(y),
        VerilogOp::Sub => x.checked_sub(y),
        VerilogOp::Mul => x.checked_mul(y),
        VerilogOp::BitAnd => Some(x & y),
        VerilogOp::BitOr => Some(x | y),
        VerilogOp::BitXor => Some(x ^ y),
        VerilogOp::Shl if (0..64).contains(&y) => x.checked_shl(y as u32),
        VerilogOp::Shr if (0..127).contains(&y) => Some(x >> y),
        _ => None,
    }
}
