"""Critic warm-up for fine-tuning PPO from a distilled policy (``legjump train --init``).

Behaviour cloning fits only the actor; the value network a fine-tuning starts with is random,
and PPO's first advantages are then noise that the policy gradient writes into the cloned
weights. For the first ``jumps`` jumps this callback freezes the actor (its MLP, the action
head and ``log_std``): the rollouts still come from the cloned policy, and only the value
function learns their returns. Then the whole policy trains as usual.
"""

from __future__ import annotations

from stable_baselines3.common.callbacks import BaseCallback


class CriticWarmupCallback(BaseCallback):
    """Keep the actor of an SB3 ``ActorCriticPolicy`` fixed in the updates on the first
    ``jumps`` jumps."""

    def __init__(self, jumps: int) -> None:
        super().__init__()
        self.jumps = jumps
        self.frozen = False

    def _actor_parameters(self):
        policy = self.model.policy
        yield from policy.mlp_extractor.policy_net.parameters()
        yield from policy.action_net.parameters()
        yield policy.log_std

    def _set_frozen(self, frozen: bool) -> None:
        for p in self._actor_parameters():
            p.requires_grad_(not frozen)
        self.frozen = frozen
        self.logger.record("train/actor_frozen", float(frozen))

    def _on_training_start(self) -> None:
        if self.num_timesteps < self.jumps:
            self._set_frozen(True)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        # PPO's update follows each rollout: the updates on the first `jumps` jumps keep the
        # actor fixed, and the first rollout that goes past them thaws it.
        if self.frozen and self.num_timesteps > self.jumps:
            self._set_frozen(False)
