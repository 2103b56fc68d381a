//! The update of [`EmifRegs`]: registered outputs, the read path (the
//! word loaded in the first driven cycle and held until the strobe ends),
//! the write path (arming, the safety locks while armed, ENC_CONFIG, the
//! sticky bits) and the synchronous reset (SPEC §2, §2.1). The struct, with
//! every port's and register's doc, is in the parent file.

use rust_hdl::prelude::*;

use super::EmifRegs;

impl Logic for EmifRegs {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self,
            clock,
            s_rd,
            s_wr,
            s_ea,
            s_ed,
            oe_r,
            data_r,
            rd_ea,
            out_en_r,
            vel_mode_r,
            qerr_fault_r,
            dac_code_r,
            dac_limit_r,
            watchdog_r,
            dac_code_wr_r,
            clear_r,
            control_wr_r,
            dac_init_r,
            wr_locked_r,
            sel_id,
            sel_config,
            sel_control,
            sel_status,
            sel_position,
            sel_velocity,
            sel_sample_count,
            sel_quad_errors,
            sel_dac_code,
            sel_dac_limit,
            sel_watchdog,
            sel_edge_time,
            sel_tick_time,
            dir_invert_r,
            index_arm_r,
            index_zero_r,
            index_gate_r,
            probe_edge_r,
            filter_r,
            index_seen_r,
            probe_seen_r,
            sel_index_pos,
            sel_probe_pos,
            sel_enc_config
        );
        // ---- outputs: registers only ----
        self.emif_ed_out.next = self.data_r.q.val();
        self.emif_ed_oe.next = self.oe_r.q.val();
        self.out_en.next = self.out_en_r.q.val();
        self.vel_mode.next = self.vel_mode_r.q.val();
        self.qerr_fault.next = self.qerr_fault_r.q.val();
        self.dac_code.next = self.dac_code_r.q.val();
        self.dac_limit.next = self.dac_limit_r.q.val();
        self.watchdog.next = self.watchdog_r.q.val();
        self.dac_code_wr.next = self.dac_code_wr_r.q.val();
        self.clear.next = self.clear_r.q.val();
        self.control_wr.next = self.control_wr_r.q.val();
        self.dac_init.next = self.dac_init_r.q.val();
        self.wr_locked.next = self.wr_locked_r.q.val();
        self.dir_invert.next = self.dir_invert_r.q.val();
        self.index_arm.next = self.index_arm_r.q.val();
        self.index_zero.next = self.index_zero_r.q.val();
        self.index_gate.next = self.index_gate_r.q.val();
        self.probe_edge.next = self.probe_edge_r.q.val();
        self.enc_filter.next = self.filter_r.q.val();
        self.index_seen.next = self.index_seen_r.q.val();
        self.probe_seen.next = self.probe_seen_r.q.val();
        // ---- read path ----
        self.rd.next = !self.emif_ce_n.val() & !self.emif_aoe_n.val() & !self.emif_are_n.val();
        self.drive.next = self.s_rd.q.val() & self.rd.val();
        self.control_rd.next = 0.into();
        if self.out_en_r.q.val() {
            self.control_rd.next = self.control_rd.val() | self.m_out_en.val();
        }
        if self.vel_mode_r.q.val() {
            self.control_rd.next = self.control_rd.val() | self.m_vel_mode.val();
        }
        if self.qerr_fault_r.q.val() {
            self.control_rd.next = self.control_rd.val() | self.m_qerr_fault.val();
        }
        self.enc_rd.next = bit_cast::<32, 4>(self.filter_r.q.val()) << 8;
        if self.dir_invert_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_dir_invert.val();
        }
        if self.index_arm_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_index_arm.val();
        }
        if self.index_zero_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_index_zero.val();
        }
        if self.index_gate_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_index_gate.val();
        }
        if self.probe_edge_r.q.val() {
            self.enc_rd.next = self.enc_rd.val() | self.m_probe_edge.val();
        }
        // an AND-OR of the registered one-hot decode (at most one sel_x is
        // set; none for an unmapped address: 0)
        self.rdata.next = 0.into();
        if self.sel_id.q.val() {
            self.rdata.next = self.rdata.val() | self.id_value.val();
        }
        if self.sel_config.q.val() {
            self.rdata.next = self.rdata.val() | self.config_word.val();
        }
        if self.sel_control.q.val() {
            self.rdata.next = self.rdata.val() | self.control_rd.val();
        }
        if self.sel_status.q.val() {
            self.rdata.next = self.rdata.val() | self.status.val();
        }
        if self.sel_position.q.val() {
            self.rdata.next = self.rdata.val() | self.position.val();
        }
        if self.sel_velocity.q.val() {
            self.rdata.next = self.rdata.val() | self.velocity.val();
        }
        if self.sel_sample_count.q.val() {
            self.rdata.next = self.rdata.val() | self.sample_count.val();
        }
        if self.sel_quad_errors.q.val() {
            self.rdata.next = self.rdata.val() | self.quad_errors.val();
        }
        if self.sel_dac_code.q.val() {
            self.rdata.next = self.rdata.val() | bit_cast::<32, 16>(self.dac_code_r.q.val());
        }
        if self.sel_dac_limit.q.val() {
            self.rdata.next = self.rdata.val() | bit_cast::<32, 16>(self.dac_limit_r.q.val());
        }
        if self.sel_watchdog.q.val() {
            self.rdata.next = self.rdata.val() | self.watchdog_r.q.val();
        }
        if self.sel_edge_time.q.val() {
            self.rdata.next = self.rdata.val() | self.edge_time.val();
        }
        if self.sel_tick_time.q.val() {
            self.rdata.next = self.rdata.val() | self.tick_time.val();
        }
        if self.sel_index_pos.q.val() {
            self.rdata.next = self.rdata.val() | self.index_pos.val();
        }
        if self.sel_probe_pos.q.val() {
            self.rdata.next = self.rdata.val() | self.probe_pos.val();
        }
        if self.sel_enc_config.q.val() {
            self.rdata.next = self.rdata.val() | self.enc_rd.val();
        }
        // ---- write path ----
        // a latched fault clears OUT_EN; OUT_EN rises only in a CONTROL
        // write with OUT_EN = 1, CLEAR = 0 and no fault; while armed the
        // safety settings are locked (model docs)
        self.commit.next = self.s_wr.q.val() & self.emif_awe_n.val();
        self.wr_clear.next = (self.s_ed.q.val() & self.m_clear.val()).any();
        self.wr_qerr_fault.next = (self.s_ed.q.val() & self.m_qerr_fault.val()).any();
        self.wr_dac_init.next = (self.s_ed.q.val() & self.m_dac_init.val()).any();
        self.dac_code_wr_r.d.next = false;
        self.clear_r.d.next = false;
        self.control_wr_r.d.next = false;
        self.dac_init_r.d.next = false;
        self.locked.next = false;
        if self.fault.val() {
            self.out_en_r.d.next = false;
        }
        // ENC_CONFIG: a written FILTER of 0 is stored as 1; INDEX_ARM
        // clears the cycle after its event unless a write commits now
        if self.s_ed.q.val().get_bits::<4>(8).any() {
            self.wr_filter.next = self.s_ed.q.val().get_bits::<4>(8);
        } else {
            self.wr_filter.next = 1.into();
        }
        self.wr_dir.next = (self.s_ed.q.val() & self.m_dir_invert.val()).any();
        self.wr_gate.next = (self.s_ed.q.val() & self.m_index_gate.val()).any();
        self.wr_edge.next = (self.s_ed.q.val() & self.m_probe_edge.val()).any();
        if self.index_latched.val() {
            self.index_arm_r.d.next = false;
        }
        if self.commit.val() {
            if self.sel_control.q.val() {
                self.out_en_r.d.next = (self.s_ed.q.val() & self.m_out_en.val()).any()
                    & !self.fault.val()
                    & (self.out_en_r.q.val() | !self.wr_clear.val());
                self.vel_mode_r.d.next = (self.s_ed.q.val() & self.m_vel_mode.val()).any();
                if self.armed.val() {
                    self.locked.next = (self.wr_qerr_fault.val() ^ self.qerr_fault_r.q.val())
                        | self.wr_dac_init.val();
                } else {
                    self.qerr_fault_r.d.next = self.wr_qerr_fault.val();
                    self.dac_init_r.d.next = self.wr_dac_init.val();
                }
                self.clear_r.d.next = self.wr_clear.val();
                self.control_wr_r.d.next = true;
            } else if self.sel_dac_code.q.val() {
                self.dac_code_r.d.next = self.s_ed.q.val().get_bits::<16>(0);
                self.dac_code_wr_r.d.next = true;
            } else if self.sel_dac_limit.q.val() {
                if self.armed.val() {
                    self.locked.next = true;
                } else {
                    self.dac_limit_r.d.next = self.s_ed.q.val().get_bits::<16>(0);
                }
            } else if self.sel_watchdog.q.val() {
                if self.armed.val() {
                    self.locked.next = true;
                } else {
                    self.watchdog_r.d.next = self.s_ed.q.val();
                }
            } else if self.sel_enc_config.q.val() {
                self.index_arm_r.d.next = (self.s_ed.q.val() & self.m_index_arm.val()).any();
                self.index_zero_r.d.next = (self.s_ed.q.val() & self.m_index_zero.val()).any();
                if self.armed.val() {
                    self.locked.next = (self.wr_dir.val() ^ self.dir_invert_r.q.val())
                        | (self.wr_gate.val() ^ self.index_gate_r.q.val())
                        | (self.wr_edge.val() ^ self.probe_edge_r.q.val())
                        | (self.wr_filter.val() != self.filter_r.q.val());
                } else {
                    self.dir_invert_r.d.next = self.wr_dir.val();
                    self.index_gate_r.d.next = self.wr_gate.val();
                    self.probe_edge_r.d.next = self.wr_edge.val();
                    self.filter_r.d.next = self.wr_filter.val();
                }
            }
        }
        // WR_LOCKED, INDEX_SEEN, PROBE_SEEN: sticky, cleared by a CLEAR
        // write (its own lock, an event at the same edge, sets them again)
        self.clearing.next = self.commit.val() & self.sel_control.q.val() & self.wr_clear.val();
        self.wr_locked_r.d.next =
            (self.wr_locked_r.q.val() & !self.clearing.val()) | self.locked.val();
        self.index_seen_r.d.next =
            (self.index_seen_r.q.val() & !self.clearing.val()) | self.index_event.val();
        self.probe_seen_r.d.next =
            (self.probe_seen_r.q.val() & !self.clearing.val()) | self.probe_event.val();
        // the word on the bus is loaded in the first driven cycle (or when
        // the sampled address changes) and held until the strobe ends
        self.oe_r.d.next = self.drive.val();
        self.holds.next = self.oe_r.q.val() & (self.rd_ea.q.val() == self.s_ea.q.val());
        if self.drive.val() {
            self.rd_ea.d.next = self.s_ea.q.val();
            if self.holds.val() {
                self.data_r.d.next = self.data_r.q.val();
            } else {
                self.data_r.d.next = self.rdata.val();
            }
        } else {
            self.data_r.d.next = 0.into();
        }
        self.s_rd.d.next = self.rd.val();
        self.s_wr.d.next = !self.emif_ce_n.val() & !self.emif_awe_n.val();
        self.s_ea.d.next = self.emif_ea.val();
        self.sel_id.d.next = self.emif_ea.val() == self.a_id.val();
        self.sel_config.d.next = self.emif_ea.val() == self.a_config.val();
        self.sel_control.d.next = self.emif_ea.val() == self.a_control.val();
        self.sel_status.d.next = self.emif_ea.val() == self.a_status.val();
        self.sel_position.d.next = self.emif_ea.val() == self.a_position.val();
        self.sel_velocity.d.next = self.emif_ea.val() == self.a_velocity.val();
        self.sel_sample_count.d.next = self.emif_ea.val() == self.a_sample_count.val();
        self.sel_quad_errors.d.next = self.emif_ea.val() == self.a_quad_errors.val();
        self.sel_dac_code.d.next = self.emif_ea.val() == self.a_dac_code.val();
        self.sel_dac_limit.d.next = self.emif_ea.val() == self.a_dac_limit.val();
        self.sel_watchdog.d.next = self.emif_ea.val() == self.a_watchdog.val();
        self.sel_edge_time.d.next = self.emif_ea.val() == self.a_edge_time.val();
        self.sel_tick_time.d.next = self.emif_ea.val() == self.a_tick_time.val();
        self.sel_index_pos.d.next = self.emif_ea.val() == self.a_index_pos.val();
        self.sel_probe_pos.d.next = self.emif_ea.val() == self.a_probe_pos.val();
        self.sel_enc_config.d.next = self.emif_ea.val() == self.a_enc_config.val();
        self.s_ed.d.next = self.emif_ed_in.val();
        // ---- synchronous reset ----
        if self.rst.val() {
            self.s_rd.d.next = false;
            self.s_wr.d.next = false;
            self.s_ea.d.next = 0.into();
            self.sel_id.d.next = !self.a_id.val().any();
            self.sel_config.d.next = !self.a_config.val().any();
            self.sel_control.d.next = !self.a_control.val().any();
            self.sel_status.d.next = !self.a_status.val().any();
            self.sel_position.d.next = !self.a_position.val().any();
            self.sel_velocity.d.next = !self.a_velocity.val().any();
            self.sel_sample_count.d.next = !self.a_sample_count.val().any();
            self.sel_quad_errors.d.next = !self.a_quad_errors.val().any();
            self.sel_dac_code.d.next = !self.a_dac_code.val().any();
            self.sel_dac_limit.d.next = !self.a_dac_limit.val().any();
            self.sel_watchdog.d.next = !self.a_watchdog.val().any();
            self.sel_edge_time.d.next = !self.a_edge_time.val().any();
            self.sel_tick_time.d.next = !self.a_tick_time.val().any();
            self.sel_index_pos.d.next = !self.a_index_pos.val().any();
            self.sel_probe_pos.d.next = !self.a_probe_pos.val().any();
            self.sel_enc_config.d.next = !self.a_enc_config.val().any();
            self.s_ed.d.next = 0.into();
            self.oe_r.d.next = false;
            self.data_r.d.next = 0.into();
            self.out_en_r.d.next = false;
            self.vel_mode_r.d.next = false;
            self.qerr_fault_r.d.next = false;
            self.dac_code_r.d.next = self.midscale.val();
            self.dac_limit_r.d.next = self.limit_reset.val();
            self.watchdog_r.d.next = self.watchdog_reset.val();
            self.dac_code_wr_r.d.next = false;
            self.clear_r.d.next = false;
            self.control_wr_r.d.next = false;
            self.dac_init_r.d.next = false;
            self.wr_locked_r.d.next = false;
            self.dir_invert_r.d.next = false;
            self.index_arm_r.d.next = false;
            self.index_zero_r.d.next = false;
            self.index_gate_r.d.next = false;
            self.probe_edge_r.d.next = false;
            self.filter_r.d.next = self.filter_reset.val();
            self.index_seen_r.d.next = false;
            self.probe_seen_r.d.next = false;
            self.rd_ea.d.next = 0.into();
        }
    }
}
