//! Lowering of rust-hdl expressions to typed IR expressions (binary
//! operators are in the sibling `binary` module).

use super::*;

impl Lower<'_> {
    pub(super) fn expr(&mut self, e: &VE) -> Result<Val, EmitError> {
        match e {
            VE::Signal(name) => self.signal(name, e),
            VE::Literal(l) => self.literal(&l.to_string(), e),
            VE::Cast(x, bits) => self.bit_cast(x, *bits, e),
            VE::Signed(x) => self.sign_cast(x, true, e),
            VE::Unsigned(x) => self.sign_cast(x, false, e),
            VE::Paren(x) => self.expr(x),
            VE::Binary(a, op, b) => self.binary(a, op, b, e),
            VE::Unary(op, x) => self.unary(op, x, e),
            VE::Index(x, i) => self.get_bit(x, i, e),
            VE::Slice(x, w, o) => self.get_bits(x, *w, o, e),
            VE::IndexReplace(x, i, v) => self.replace_bit(x, i, v, e),
        }
    }

    /// A name: a loop index, a symbol or an enum label.
    fn signal(&self, name: &str, e: &VE) -> Result<Val, EmitError> {
        if let Some((_, v)) = self.loops.iter().rev().find(|(n, _)| n == name) {
            return Ok(Val::Int(*v));
        }
        if let Some(&s) = self.by_rust.get(name) {
            let sym = &self.syms[s];
            if sym.is_clock {
                return Err(self.err(e, "a clock used as data"));
            }
            if sym.kind == SymKind::ClockStub {
                return Err(self.err(e, "a sub-block clock read as data"));
            }
            return Ok(Val::S(TEx::new(Ex::Sig(s), sym.ty)));
        }
        if let Some(&(v, w)) = self.enums.get(name) {
            return Ok(Val::S(TEx::lit(v, Ty::u(w))));
        }
        if name.ends_with("$next") {
            return Err(self.err(e, "reads `.next`"));
        }
        Err(self.err(e, format!("unknown signal `{}`", name.replace('$', "."))))
    }

    /// A literal: one bit is typed, wider ones are untyped integers.
    fn literal(&self, txt: &str, e: &VE) -> Result<Val, EmitError> {
        let (bits, v) = parse_vlit(txt).ok_or_else(|| self.err(e, format!("literal `{txt}`")))?;
        if bits == 1 {
            Ok(Val::S(TEx::lit(v, Ty::u(1))))
        } else if txt.contains('-') {
            Ok(Val::Int(-((v.wrapping_neg() & mask(bits)) as i128)))
        } else {
            Ok(Val::Int(v as i128))
        }
    }

    /// `bit_cast::<bits>(x)`: zero-extends or truncates.
    fn bit_cast(&mut self, x: &VE, bits: usize, e: &VE) -> Result<Val, EmitError> {
        if bits == 0 || bits > 128 {
            return Err(self.err(e, format!("cast to {bits} bits (supported 1..=128)")));
        }
        match self.expr(x)? {
            Val::Int(v) => Ok(Val::S(self.fit_int(v, Ty::u(bits), e)?)),
            Val::S(t) => {
                let t = self.unsigned(t);
                Ok(Val::S(self.resize_to(t, bits, false)))
            }
        }
    }

    /// `signed_cast(x)` / `unsigned_cast(x)`: the same bits.
    fn sign_cast(&mut self, x: &VE, signed: bool, e: &VE) -> Result<Val, EmitError> {
        match self.expr(x)? {
            Val::Int(_) => Err(self.err(e, "signedness cast of an untyped literal")),
            Val::S(t) => {
                let ty = Ty {
                    width: t.ty.width,
                    signed,
                };
                Ok(Val::S(if t.ty.signed == signed {
                    t
                } else {
                    TEx::new(Ex::Reinterpret(Box::new(t)), ty)
                }))
            }
        }
    }

    /// `!x`, `-x` and the reductions `all/any/xor`.
    fn unary(&mut self, op: &VerilogOpUnary, x: &VE, e: &VE) -> Result<Val, EmitError> {
        let v = self.expr(x)?;
        match (op, v) {
            (VerilogOpUnary::Neg, Val::Int(i)) => Ok(Val::Int(-i)),
            (_, Val::Int(_)) => Err(self.err(e, "operator applied to an untyped literal")),
            (VerilogOpUnary::Not, Val::S(t)) => {
                let ty = t.ty;
                Ok(Val::S(TEx::new(Ex::Not(Box::new(t)), ty)))
            }
            (VerilogOpUnary::Neg, Val::S(t)) => {
                let ty = t.ty;
                Ok(Val::S(TEx::new(Ex::Neg(Box::new(t)), ty)))
            }
            (r, Val::S(t)) => {
                let op = match r {
                    VerilogOpUnary::All => RedOp::And,
                    VerilogOpUnary::Any => RedOp::Or,
                    _ => RedOp::Xor,
                };
                Ok(Val::S(TEx::new(Ex::Reduce(op, Box::new(t)), Ty::u(1))))
            }
        }
    }

    /// `x.get_bit(i)`.
    fn get_bit(&mut self, x: &VE, i: &VE, e: &VE) -> Result<Val, EmitError> {
        let Val::S(t) = self.expr(x)? else {
            return Err(self.err(e, "bit of an untyped literal"));
        };
        match self.expr(i)? {
            Val::Int(k) => {
                let k = usize::try_from(k).map_err(|_| self.err(e, "negative bit index"))?;
                if k >= t.ty.width {
                    return Err(self.err(e, format!("bit {k} of a {}", ty_str(t.ty))));
                }
                Ok(Val::S(self.select(t, k, 1)))
            }
            Val::S(k) => {
                let t = self.unsigned(t);
                let sh = self.shr(t, Val::S(k), e)?;
                Ok(Val::S(self.select(sh, 0, 1)))
            }
        }
    }

    /// `x.get_bits::<w>(o)`.
    fn get_bits(&mut self, x: &VE, w: usize, o: &VE, e: &VE) -> Result<Val, EmitError> {
        let Val::S(t) = self.expr(x)? else {
            return Err(self.err(e, "bits of an untyped literal"));
        };
        if w == 0 || w > 128 {
            return Err(self.err(e, format!("slice of {w} bits (supported 1..=128)")));
        }
        let t = self.unsigned(t);
        match self.expr(o)? {
            Val::Int(k) => {
                let k = usize::try_from(k).map_err(|_| self.err(e, "negative offset"))?;
                if k > t.ty.width {
                    return Err(self.err(e, format!("offset {k} past a {}", ty_str(t.ty))));
                }
                Ok(Val::S(self.select(t, k, w)))
            }
            Val::S(k) => {
                let sh = self.shr(t, Val::S(k), e)?;
                Ok(Val::S(self.select(sh, 0, w)))
            }
        }
    }

    /// `x.replace_bit(i, v)`: `(x & !(1 << i)) | (v << i)`.
    fn replace_bit(&mut self, x: &VE, i: &VE, v: &VE, e: &VE) -> Result<Val, EmitError> {
        let Val::S(t) = self.expr(x)? else {
            return Err(self.err(e, "replace_bit on an untyped literal"));
        };
        let ty = t.ty;
        let bit = match self.expr(v)? {
            Val::S(b) if b.ty.width == 1 => b,
            _ => return Err(self.err(e, "replace_bit value is not a bit")),
        };
        let bit = self.resize_to(bit, ty.width, ty.signed);
        let one = TEx::lit(1, ty);
        let at = match self.expr(i)? {
            Val::Int(k) => {
                let k = usize::try_from(k).map_err(|_| self.err(e, "negative bit index"))?;
                if k >= ty.width {
                    return Err(self.err(e, format!("bit {k} of a {}", ty_str(ty))));
                }
                Amount::Const(k)
            }
            Val::S(k) => Amount::Value(self.unsigned(k)),
        };
        Ok(Val::S(overwrite(t, one, bit, &at)))
    }
}
