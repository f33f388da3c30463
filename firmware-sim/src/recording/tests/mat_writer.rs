//! A tiny Level-5 MAT-file writer for fixtures, and the CWRU- and MFPT-like files built with it.

use std::io::Write;

pub struct W {
    pub big: bool,
}

impl W {
    pub fn u32(&self, v: u32) -> [u8; 4] {
        if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    }

    pub fn element(&self, ty: u32, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(&self.u32(ty));
        out.extend_from_slice(&self.u32(data.len() as u32));
        out.extend_from_slice(data);
        while out.len() % 8 != 0 {
            out.push(0);
        }
        out
    }

    pub fn small(&self, ty: u32, data: &[u8]) -> Vec<u8> {
        assert!(data.len() <= 4);
        let mut out = self.u32(((data.len() as u32) << 16) | ty).to_vec();
        out.extend_from_slice(data);
        out.resize(8, 0);
        out
    }

    pub fn matrix(&self, class: u8, dims: &[i32], name: &str, body: &[u8]) -> Vec<u8> {
        let mut inner = self.element(6, &[self.u32(u32::from(class)), self.u32(0)].concat());
        let dims_b: Vec<u8> = dims.iter().flat_map(|&d| self.u32(d as u32)).collect();
        inner.extend(self.element(5, &dims_b));
        if !name.is_empty() && name.len() <= 4 {
            inner.extend(self.small(1, name.as_bytes()));
        } else {
            inner.extend(self.element(1, name.as_bytes()));
        }
        inner.extend_from_slice(body);
        self.element(14, &inner)
    }

    pub fn doubles(&self, name: &str, v: &[f64]) -> Vec<u8> {
        let data: Vec<u8> = v
            .iter()
            .flat_map(|x| {
                if self.big {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                }
            })
            .collect();
        self.matrix(6, &[v.len() as i32, 1], name, &self.element(9, &data))
    }

    /// A double scalar stored as miUINT16 (as MATLAB does for small integers).
    pub fn double_u16(&self, name: &str, v: u16) -> Vec<u8> {
        let b = if self.big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        self.matrix(6, &[1, 1], name, &self.small(4, &b))
    }

    /// A double scalar stored as miUINT8.
    pub fn double_u8(&self, name: &str, v: u8) -> Vec<u8> {
        self.matrix(6, &[1, 1], name, &self.small(2, &[v]))
    }

    pub fn chars(&self, name: &str, s: &str) -> Vec<u8> {
        self.matrix(4, &[1, s.len() as i32], name, &self.small(16, s.as_bytes()))
    }

    pub fn structure(&self, name: &str, fields: &[(&str, Vec<u8>)]) -> Vec<u8> {
        let fnl = 8_usize;
        let mut body = self.small(5, &self.u32(fnl as u32));
        let mut names = Vec::new();
        for (f, _) in fields {
            let mut n = f.as_bytes().to_vec();
            n.resize(fnl, 0);
            names.extend(n);
        }
        body.extend(self.element(1, &names));
        for (_, m) in fields {
            body.extend_from_slice(m);
        }
        self.matrix(2, &[1, 1], name, &body)
    }

    pub fn file(&self, vars: &[Vec<u8>], compress: bool) -> Vec<u8> {
        let mut text = b"MATLAB 5.0 MAT-file, Platform: test, Created on: today".to_vec();
        text.resize(116, b' ');
        text.extend_from_slice(&[0; 8]);
        if self.big {
            text.extend_from_slice(&[0x01, 0x00]);
            text.extend_from_slice(b"MI");
        } else {
            text.extend_from_slice(&[0x00, 0x01]);
            text.extend_from_slice(b"IM");
        }
        for v in vars {
            if compress {
                let mut z =
                    flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
                z.write_all(v).unwrap();
                let z = z.finish().unwrap();
                text.extend_from_slice(&self.u32(15));
                text.extend_from_slice(&self.u32(z.len() as u32));
                text.extend_from_slice(&z);
            } else {
                text.extend_from_slice(v);
            }
        }
        text
    }
}

pub(super) fn cwru_like(big: bool, compress: bool) -> Vec<u8> {
    let w = W { big };
    let de: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.01 - 0.2).collect();
    let fe: Vec<f64> = (0..50).map(|i| -f64::from(i)).collect();
    w.file(
        &[
            w.doubles("X099_DE_time", &de),
            w.doubles("X099_FE_time", &fe),
            w.double_u16("X099RPM", 1796),
        ],
        compress,
    )
}

pub(super) fn mfpt_like(big: bool, compress: bool) -> Vec<u8> {
    let w = W { big };
    let gs: Vec<f64> = (0..40).map(|i| f64::from(i).sin()).collect();
    let s = w.structure(
        "bearing",
        &[
            ("rate", w.double_u8("", 25)),
            ("load", w.chars("", "150")),
            ("gs", w.doubles("", &gs)),
            ("sr", w.double_u16("", 48828)),
        ],
    );
    w.file(&[s, w.doubles("BPFO", &[81.125])], compress)
}
