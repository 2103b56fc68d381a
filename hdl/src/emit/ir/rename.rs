//! Module names chosen by the caller: the module at an instance path gets
//! a given name (`jcservo_core.encoder.fa` → `jcservo_core_filter`), and
//! every instance of it follows.
//!
//! ```text
//!  build_design: child = <parent>_<field>   jcservo_core_encoder_fa (u_fa, u_fb, … share it)
//!  rename("encoder.fa" → jcservo_core_filter)  the module and every `jcservo_core_encoder_fa u_…`
//! ```
//!
//! A path that names no module, a name that is not legal or that another
//! module already has, is an error naming the path: nothing is renamed
//! silently wrong.

use super::{Design, SymKind};
use crate::emit::docs::FieldDocs;
use crate::emit::names::legalise;
use crate::emit::EmitError;

impl Design {
    /// Renames the module whose first (or a further) instance is at
    /// `top_name.path`, for each `(path, name)` of `names`, and every
    /// instance of it.
    pub(crate) fn rename(
        &mut self,
        top_name: &str,
        names: &[(&str, String)],
    ) -> Result<(), EmitError> {
        for (path, name) in names {
            let full = format!("{top_name}.{path}");
            let bad = |reason: String| EmitError::BadArgument {
                param: format!("module name for `{path}`"),
                reason,
            };
            if legalise(name) != *name || !name.starts_with(|c: char| c.is_ascii_lowercase()) {
                return Err(bad(format!("`{name}` is not a legal module name")));
            }
            let Some(k) = self
                .modules
                .iter()
                .position(|m| m.path == full || m.also.contains(&full))
            else {
                return Err(bad(format!("no module is instantiated at `{full}`")));
            };
            let old = self.modules[k].name.clone();
            if old == *name {
                continue;
            }
            if self.modules.iter().any(|m| m.name == *name) {
                return Err(bad(format!("another module is already named `{name}`")));
            }
            self.modules[k].name = name.clone();
            for m in &mut self.modules {
                for i in m.instances.iter_mut().filter(|i| i.module == old) {
                    i.module = name.clone();
                }
            }
        }
        Ok(())
    }

    /// Gives the symbols of the module at `top_name.path` (`""`: the top)
    /// the docs of the fields they come from: a port, constant or local its
    /// own field's, a register's `d` and `q` the register field's.
    pub(crate) fn document(
        &mut self,
        top_name: &str,
        path: &str,
        docs: &FieldDocs,
    ) -> Result<(), EmitError> {
        let full = if path.is_empty() {
            top_name.to_string()
        } else {
            format!("{top_name}.{path}")
        };
        let Some(m) = self
            .modules
            .iter_mut()
            .find(|m| m.path == full || m.also.contains(&full))
        else {
            return Err(EmitError::BadArgument {
                param: format!("field docs for `{path}`"),
                reason: format!("no module is instantiated at `{full}`"),
            });
        };
        for s in &mut m.syms {
            let field = match s.kind {
                SymKind::RegD | SymKind::RegQ(_) => s.rust.split('$').next().unwrap_or(""),
                SymKind::In
                | SymKind::Out
                | SymKind::InOut
                | SymKind::Const(_)
                | SymKind::Local => s.rust.as_str(),
                _ => continue,
            };
            s.doc = docs.get(field).cloned();
        }
        Ok(())
    }
}
