classdef Agent < handle
    %OCEAN_NAV.AGENT Flies a policy (an OceanNavAgent handle): builds the observations the
    %policy was trained with and keeps their history. One thread at a time; reset between
    %missions. Released when the object is deleted or cleared.
    %   agent = ocean_nav.Agent(policy);                                   % greedy, one vehicle
    %   agent = ocean_nav.Agent(policy, 'selection', 'sample', 'seed', 7, 'vehicle_count', 4);
    %   [u, p] = agent.act(field, [x_m y_m heading_rad], [goal_x_m goal_y_m], t_s);

    properties (SetAccess = private)
        Pointer     % lib.pointer to the OceanNavAgent
        Options     % its OceanNavAgentOptions
        NumActions  % K
    end

    methods
        function obj = Agent(policy, varargin)
            out = libstruct('OceanNavAgentOptions');
            status = calllib('ocean_nav', 'ocean_nav_agent_options_default', out);
            ocean_nav.check(status, 'ocean_nav_agent_options_default');
            options = get(out);
            for k = 1:2:numel(varargin)
                if strcmpi(varargin{k}, 'selection') && (ischar(varargin{k + 1}) || isstring(varargin{k + 1}))
                    varargin{k + 1} = int32(find(strcmpi(varargin{k + 1}, {'greedy', 'sample'})) - 1);
                    if isempty(varargin{k + 1})
                        error('ocean_nav:INVALID_ARGUMENT', 'selection is ''greedy'' or ''sample''');
                    end
                end
            end
            options = ocean_nav.set_fields(options, varargin{:});
            handle = libpointer('voidPtrPtr');
            status = calllib('ocean_nav', 'ocean_nav_agent_new', policy.Pointer, options, handle);
            ocean_nav.check(status, 'ocean_nav_agent_new');
            obj.Pointer = handle.Value;
            obj.Options = options;
            obj.NumActions = double(policy.Info.num_actions);
        end

        function [turn_rate_radps, probabilities] = act(obj, field, state, goal, t_s)
            %ACT One decision: the turn rate (rad/s) to command and the K action probabilities.
            %Call once per step of the policy's dt_s.
            s = struct('x_m', state(1), 'y_m', state(2), 'heading_rad', state(3));
            u = libpointer('doublePtr', 0);
            p = libpointer('doublePtr', zeros(1, obj.NumActions));
            status = calllib('ocean_nav', 'ocean_nav_agent_act', obj.Pointer, field.Pointer, s, goal(1), goal(2), t_s, ...
                u, p, uint64(obj.NumActions));
            ocean_nav.check(status, 'ocean_nav_agent_act');
            turn_rate_radps = u.Value;
            probabilities = p.Value;
        end

        function [turn_rates_radps, probabilities] = act_batch(obj, field, states, goals, t_s)
            %ACT_BATCH Decisions for every vehicle of a batch agent: STATES is N x 3, GOALS N x 2;
            %TURN_RATES_RADPS is N x 1 and PROBABILITIES N x K.
            n = size(states, 1);
            template = struct('x_m', 0, 'y_m', 0, 'heading_rad', 0);
            buffer = repmat(template, 1, n);
            for k = 1:n
                buffer(k) = struct('x_m', states(k, 1), 'y_m', states(k, 2), 'heading_rad', states(k, 3));
            end
            packed = libpointer('OceanNavStatePtr', buffer);
            g = reshape(goals', 1, []);                       % x, y per vehicle
            u = libpointer('doublePtr', zeros(1, n));
            p = libpointer('doublePtr', zeros(1, n * obj.NumActions));
            status = calllib('ocean_nav', 'ocean_nav_agent_act_batch', obj.Pointer, field.Pointer, packed, g, uint64(n), ...
                t_s, u, p, uint64(n * obj.NumActions));
            ocean_nav.check(status, 'ocean_nav_agent_act_batch');
            turn_rates_radps = u.Value(:);
            probabilities = reshape(p.Value, obj.NumActions, n)';   % the library writes row-major
        end

        function reset(obj)
            %RESET Forgets the observation history (and re-seeds the sampler).
            status = calllib('ocean_nav', 'ocean_nav_agent_reset', obj.Pointer);
            ocean_nav.check(status, 'ocean_nav_agent_reset');
        end

        function delete(obj)
            %DELETE Releases the agent (ocean_nav_agent_free).
            if ~isempty(obj.Pointer) && libisloaded('ocean_nav')
                calllib('ocean_nav', 'ocean_nav_agent_free', obj.Pointer);
            end
            obj.Pointer = [];
        end
    end
end
