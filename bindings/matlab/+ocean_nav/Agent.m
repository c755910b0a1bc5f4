classdef Agent < handle
    %OCEAN_NAV.AGENT Flies a policy (an OceanNavAgent handle): builds the observations the
    %policy was trained with and keeps their history. Reset between missions. Released when the
    %object is deleted or cleared.
    %   agent = ocean_nav.Agent(policy);                                   % greedy, one vehicle
    %   agent = ocean_nav.Agent(policy, 'selection', 'sample', 'seed', 7, 'vehicle_count', 4);
    %   [u, p] = agent.act(field, [x_m y_m heading_rad], [goal_x_m goal_y_m], t_s);

    properties (SetAccess = private)
        Handle      % the gateway's uint64 handle of the OceanNavAgent
        Options     % its agent options
        NumActions  % K
    end

    methods
        function obj = Agent(policy, varargin)
            options = ocean_nav_mex('agent_options_default');
            for k = 1:2:numel(varargin)
                if strcmpi(varargin{k}, 'selection') && (ischar(varargin{k + 1}) || isstring(varargin{k + 1}))
                    code = find(strcmpi(varargin{k + 1}, {'greedy', 'sample'})) - 1;
                    if isempty(code)
                        error('ocean_nav:INVALID_ARGUMENT', 'selection is ''greedy'' or ''sample''');
                    end
                    varargin{k + 1} = code;
                end
            end
            options = ocean_nav.set_fields(options, varargin{:});
            obj.Handle = ocean_nav_mex('agent_new', policy.Handle, options);
            obj.Options = options;
            obj.NumActions = double(policy.Info.num_actions);
        end

        function [turn_rate_radps, probabilities] = act(obj, field, state, goal, t_s)
            %ACT One decision: the turn rate (rad/s) to command and the K action probabilities.
            %Call once per step of the policy's dt_s.
            [turn_rate_radps, probabilities] = ocean_nav_mex('agent_act', obj.Handle, field.Handle, state, goal, t_s, obj.NumActions);
        end

        function [turn_rates_radps, probabilities] = act_batch(obj, field, states, goals, t_s)
            %ACT_BATCH Decisions for every vehicle of a batch agent: STATES is N x 3, GOALS N x 2;
            %TURN_RATES_RADPS is N x 1 and PROBABILITIES N x K.
            [turn_rates_radps, probabilities] = ocean_nav_mex('agent_act_batch', obj.Handle, field.Handle, states, goals, ...
                t_s, obj.NumActions);
        end

        function reset(obj)
            %RESET Forgets the observation history (and re-seeds the sampler).
            ocean_nav_mex('agent_reset', obj.Handle);
        end

        function delete(obj)
            %DELETE Releases the agent (ocean_nav_agent_free).
            if ~isempty(obj.Handle)
                ocean_nav_mex('agent_free', obj.Handle);
            end
            obj.Handle = [];
        end
    end
end
